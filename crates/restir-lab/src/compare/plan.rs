//! What a comparison renders: the estimator configurations and how long each renders.

use std::time::Duration;

use anyhow::{Context, Result};
use restir_gpu::{
    BiasMode, Method, NeeStrategy, RenderSettings, RestirSettings, Shading, Visibility,
};

/// Iterations a time-budgeted render may run at most (the budget ends it long before).
const EQUAL_TIME_MAX_SPP: u32 = 1 << 24;

/// One estimator configuration of the comparison: the method and, for `restir`, the choices
/// the comparison varies. The other parameters (candidates, passes, neighbours, radius,
/// M cap) are the base settings' ([`Configuration::settings`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Configuration {
    /// nee with its strategy: `nee` (MIS, the baseline), `nee-light`, `nee-bsdf`.
    Nee(NeeStrategy),
    Ris,
    Restir {
        bias: BiasMode,
        reuse_iterations: bool,
        shading: Shading,
        visibility: Visibility,
    },
}

impl Configuration {
    /// nee with the light and the BSDF sample combined by MIS: the baseline of the ratios.
    pub const fn nee() -> Self {
        Self::Nee(NeeStrategy::Mis)
    }

    /// nee with one strategy alone (`NeeStrategy::Light` or `Bsdf`), or both.
    pub const fn nee_strategy(strategy: NeeStrategy) -> Self {
        Self::Nee(strategy)
    }

    pub const fn ris() -> Self {
        Self::Ris
    }

    /// restir with `bias` and reuse across iterations on or off, shading the inputs.
    pub const fn restir(bias: BiasMode, reuse_iterations: bool) -> Self {
        Self::Restir {
            bias,
            reuse_iterations,
            shading: Shading::Inputs,
            visibility: Visibility::Reuse,
        }
    }

    /// restir with visibility only in the shading (which then shades the selected sample).
    pub const fn unshadowed(bias: BiasMode, reuse_iterations: bool) -> Self {
        Self::Restir {
            bias,
            reuse_iterations,
            shading: Shading::Selected,
            visibility: Visibility::Shade,
        }
    }

    /// This configuration with `shading` (for restir; the others are unchanged).
    pub const fn with_shading(self, shading: Shading) -> Self {
        match self {
            Self::Restir {
                bias,
                reuse_iterations,
                visibility,
                ..
            } => Self::Restir {
                bias,
                reuse_iterations,
                shading,
                visibility,
            },
            other => other,
        }
    }

    /// The method's name: `nee`, `ris` or `restir`.
    pub fn method_name(&self) -> &'static str {
        match self {
            Self::Nee(_) => "nee",
            Self::Ris => "ris",
            Self::Restir { .. } => "restir",
        }
    }

    /// `nee[-light|-bsdf]`, `ris`, `restir-<bias>[-no-reuse][-selected][-unshadowed[-inputs]]`.
    pub fn label(&self) -> String {
        if let Self::Nee(strategy) = *self {
            return match strategy {
                NeeStrategy::Mis => "nee".to_string(),
                other => format!("nee-{}", other.name()),
            };
        }
        let Self::Restir {
            bias,
            reuse_iterations,
            shading,
            visibility,
        } = *self
        else {
            return self.method_name().to_string();
        };
        let mut label = format!("restir-{}", bias.name());
        if !reuse_iterations {
            label.push_str("-no-reuse");
        }
        if shading == Shading::Selected && visibility == Visibility::Reuse {
            label.push_str("-selected");
        }
        if visibility == Visibility::Shade {
            label.push_str("-unshadowed");
            if shading == Shading::Inputs {
                label.push_str("-inputs");
            }
        }
        label
    }

    /// The bias mode, where the method has one.
    pub fn bias(&self) -> Option<BiasMode> {
        match self {
            Self::Restir { bias, .. } => Some(*bias),
            _ => None,
        }
    }

    /// Reuse across iterations, where the method has it.
    pub fn reuse_iterations(&self) -> Option<bool> {
        match self {
            Self::Restir {
                reuse_iterations, ..
            } => Some(*reuse_iterations),
            _ => None,
        }
    }

    /// The shading of the final reservoirs, where the method has them: `selected` wherever
    /// the mode cannot shade the inputs ([`RestirSettings::shades_inputs`]).
    pub fn shading(&self) -> Option<Shading> {
        match self.settings(&RenderSettings::default()).method {
            Method::Restir(r) if r.shading == Shading::Inputs && !r.shades_inputs() => {
                Some(Shading::Selected)
            }
            Method::Restir(r) => Some(r.shading),
            _ => None,
        }
    }

    /// Where visibility enters, where the method reuses.
    pub fn visibility(&self) -> Option<Visibility> {
        match self {
            Self::Restir { visibility, .. } => Some(*visibility),
            _ => None,
        }
    }

    /// `base` with this configuration's method. Its candidate count is `base`'s, and restir's
    /// other parameters are those of `base`'s restir method (the defaults where `base`'s
    /// method is not restir), with this configuration's bias mode, reuse and shading.
    pub fn settings(&self, base: &RenderSettings) -> RenderSettings {
        let mut resampling = base.method.restir_settings().copied().unwrap_or_default();
        resampling.candidates = base.method.candidates().unwrap_or(resampling.candidates);
        let nee_strategy = match *self {
            Self::Nee(strategy) => strategy,
            _ => base.nee_strategy,
        };
        let method = match *self {
            Self::Nee(_) => Method::Nee,
            Self::Ris => Method::Ris {
                candidates: resampling.candidates,
            },
            Self::Restir {
                bias,
                reuse_iterations,
                shading,
                visibility,
            } => Method::Restir(RestirSettings {
                bias,
                reuse_iterations,
                shading,
                visibility,
                ..resampling
            }),
        };
        RenderSettings {
            method,
            nee_strategy,
            ..base.clone()
        }
    }
}

/// nee (and each of its strategies alone); ris; restir with every bias mode (reuse across iterations on, shading the inputs);
/// restir mis with the other three combinations of reuse across iterations and shading.
/// `nee` comes first: the other rows' ratios refer to it.
pub fn standard_configurations() -> Vec<Configuration> {
    let mut configs = vec![
        Configuration::nee(),
        Configuration::nee_strategy(NeeStrategy::Light),
        Configuration::nee_strategy(NeeStrategy::Bsdf),
        Configuration::ris(),
    ];
    configs.extend(
        BiasMode::ALL
            .iter()
            .map(|&b| Configuration::restir(b, true)),
    );
    let mis = |reuse| Configuration::restir(BiasMode::Mis, reuse);
    configs.extend([
        mis(false),
        mis(true).with_shading(Shading::Selected),
        mis(false).with_shading(Shading::Selected),
        Configuration::restir(BiasMode::PostMis, false),
        Configuration::unshadowed(BiasMode::Pairwise, true),
        Configuration::unshadowed(BiasMode::Pairwise, false),
        Configuration::unshadowed(BiasMode::PostMis, true),
        Configuration::unshadowed(BiasMode::PostMis, false),
        Configuration::unshadowed(BiasMode::Pairwise, true).with_shading(Shading::Inputs),
        Configuration::unshadowed(BiasMode::Pairwise, false).with_shading(Shading::Inputs),
        Configuration::unshadowed(BiasMode::Mis, false).with_shading(Shading::Inputs),
    ]);
    configs
}

/// Parses `--only` labels into configurations (all of them where none is given).
pub fn select_configurations(only: &[String]) -> Result<Vec<Configuration>> {
    let all = standard_configurations();
    if only.is_empty() {
        return Ok(all);
    }
    only.iter()
        .map(|label| {
            all.iter()
                .find(|c| c.label() == *label)
                .copied()
                .with_context(|| {
                    format!(
                        "unknown configuration `{label}` in --only: expected one of {}",
                        all.iter().map(|c| c.label()).collect::<Vec<_>>().join(", ")
                    )
                })
        })
        .collect()
}

/// How long each configuration renders.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    EqualSpp(u32),
    EqualTime(Duration),
}

impl Budget {
    /// The budget's name in the table.
    pub fn name(&self) -> &'static str {
        match self {
            Budget::EqualSpp(_) => "equal spp",
            Budget::EqualTime(_) => "equal time",
        }
    }

    /// The budget's name in the JSON.
    pub fn key(&self) -> &'static str {
        match self {
            Budget::EqualSpp(_) => "equal_spp",
            Budget::EqualTime(_) => "equal_time",
        }
    }

    /// `settings` with this budget's iterations and time budget.
    pub fn apply(&self, settings: RenderSettings) -> RenderSettings {
        let (spp, time_budget) = match *self {
            Budget::EqualSpp(spp) => (spp, None),
            Budget::EqualTime(t) => (EQUAL_TIME_MAX_SPP, Some(t)),
        };
        RenderSettings {
            spp,
            time_budget,
            ..settings
        }
    }
}

/// The equal-time budget of a comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EqualTime {
    /// No equal-time renders.
    Skip,
    /// The wall time `nee` took at equal spp.
    NeeTime,
    Budget(Duration),
}

/// What [`crate::compare::compare`] renders.
#[derive(Clone, Debug)]
pub struct Plan {
    /// `nee` is added first where missing.
    pub configs: Vec<Configuration>,
    /// Iterations of every configuration at equal spp.
    pub spp: u32,
    pub equal_time: EqualTime,
    /// Block side in pixels of the block-by-block comparison.
    pub block: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_and_labels() {
        let labels: Vec<String> = standard_configurations()
            .iter()
            .map(|c| c.label())
            .collect();
        assert_eq!(
            labels,
            [
                "nee",
                "nee-light",
                "nee-bsdf",
                "ris",
                "restir-none",
                "restir-naive",
                "restir-mis",
                "restir-hmis",
                "restir-pairwise",
                "restir-post-mis",
                "restir-mis-no-reuse",
                "restir-mis-selected",
                "restir-mis-no-reuse-selected",
                "restir-post-mis-no-reuse",
                "restir-pairwise-unshadowed",
                "restir-pairwise-no-reuse-unshadowed",
                "restir-post-mis-unshadowed",
                "restir-post-mis-no-reuse-unshadowed",
                "restir-pairwise-unshadowed-inputs",
                "restir-pairwise-no-reuse-unshadowed-inputs",
                "restir-mis-no-reuse-unshadowed-inputs",
            ]
        );
        let picked = select_configurations(&["ris".into(), "restir-mis-no-reuse".into()]).unwrap();
        assert_eq!(
            picked,
            [
                Configuration::ris(),
                Configuration::restir(BiasMode::Mis, false)
            ]
        );
        assert!(select_configurations(&["restir-bogus".into()]).is_err());
        assert_eq!(
            Configuration::ris().with_shading(Shading::Selected).label(),
            "ris"
        );
    }

    #[test]
    fn settings_keep_the_base_parameters() {
        let resampling = RestirSettings {
            candidates: 7,
            neighbors: 3,
            radius: 10.0,
            ..Default::default()
        };
        let base = RenderSettings {
            width: 9,
            method: Method::Restir(resampling),
            ..Default::default()
        };
        let s = Configuration::restir(BiasMode::Pairwise, false).settings(&base);
        let expected = RestirSettings {
            bias: BiasMode::Pairwise,
            reuse_iterations: false,
            shading: Shading::Inputs,
            visibility: Visibility::Reuse,
            ..resampling
        };
        assert_eq!(s.method, Method::Restir(expected));
        assert_eq!(s.width, 9);
        let ris = Configuration::ris().settings(&base).method;
        assert_eq!(ris, Method::Ris { candidates: 7 });
        assert_eq!(Configuration::nee().settings(&base).method, Method::Nee);
        // From a base that is not restir: its candidates, restir's other defaults.
        let base = RenderSettings {
            method: Method::Ris { candidates: 5 },
            ..Default::default()
        };
        let s = Configuration::restir(BiasMode::Mis, true).settings(&base);
        let expected = RestirSettings {
            candidates: 5,
            bias: BiasMode::Mis,
            reuse_iterations: true,
            shading: Shading::Inputs,
            visibility: Visibility::Reuse,
            ..Default::default()
        };
        assert_eq!(s.method, Method::Restir(expected));
    }

    #[test]
    fn budgets_set_the_iterations() {
        let s = Budget::EqualSpp(3).apply(RenderSettings::default());
        assert_eq!((s.spp, s.time_budget), (3, None));
        let t = Duration::from_millis(250);
        let s = Budget::EqualTime(t).apply(RenderSettings::default());
        assert_eq!((s.spp, s.time_budget), (EQUAL_TIME_MAX_SPP, Some(t)));
    }
}
