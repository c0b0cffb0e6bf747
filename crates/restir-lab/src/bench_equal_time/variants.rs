//! Which Mitsuba variant's time is the bench's T: every variant renders the same request
//! (scene, size, spp, seed), and T is the `mi.render` time of the fastest that rendered; a
//! variant that failed (llvm_ad_rgb without a usable libLLVM: none found, or LLVM 15's
//! `Cannot select ... fmaximum` abort) is reported and left out, so that the bench falls back
//! to the others (scalar_rgb) instead of stopping.

/// The variants the bench times by default: Mitsuba's JIT-compiled, vectorised `llvm_ad_rgb`
/// (needs libLLVM) and `scalar_rgb` (the correctness tests' variant, needs nothing).
pub const DEFAULT_VARIANTS: [&str; 2] = ["llvm_ad_rgb", "scalar_rgb"];

/// One variant's timed render: its `mi.render` seconds, or why it failed.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantOutcome {
    pub variant: String,
    pub render_s: Result<f64, String>,
}

impl VariantOutcome {
    /// Its time, where it rendered and the time is a time (finite, not negative).
    pub fn time(&self) -> Option<f64> {
        self.render_s
            .as_ref()
            .ok()
            .copied()
            .filter(|t| t.is_finite() && *t >= 0.0)
    }

    /// Why it does not count: its error, or a time that is no time.
    pub fn failure(&self) -> Option<String> {
        match &self.render_s {
            Err(e) => Some(e.clone()),
            Ok(t) if self.time().is_none() => Some(format!("its render time {t} is no time")),
            Ok(_) => None,
        }
    }
}

/// The index of the variant whose time is T: the fastest of those that rendered (the first
/// of equal ones). An error, naming every variant's failure, where none rendered.
pub fn choose_variant(outcomes: &[VariantOutcome]) -> Result<usize, String> {
    let mut best: Option<(usize, f64)> = None;
    for (i, o) in outcomes.iter().enumerate() {
        if let Some(t) = o.time() {
            if best.is_none_or(|(_, b)| t < b) {
                best = Some((i, t));
            }
        }
    }
    best.map(|(i, _)| i).ok_or_else(|| {
        if outcomes.is_empty() {
            return "no Mitsuba variant to time".to_string();
        }
        let why: Vec<String> = outcomes
            .iter()
            .map(|o| format!("{}: {}", o.variant, o.failure().unwrap_or_default()))
            .collect();
        format!("no Mitsuba variant rendered ({})", why.join("; "))
    })
}

/// A failed run's error in one line: its first line (what failed, with the exit status) and
/// the telling line of Mitsuba's output (the script's `error: ...`, an `LLVM ERROR`, else
/// the last line), at most 400 characters.
pub fn failure_summary(error: &str) -> String {
    let lines: Vec<&str> = error
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let Some(head) = lines.first() else {
        return String::new();
    };
    let telling = lines[1..]
        .iter()
        .find(|l| l.starts_with("error:") || l.contains("LLVM ERROR"))
        .or(lines[1..].last());
    let mut s = match telling {
        Some(t) => format!("{head} {t}"),
        None => head.to_string(),
    };
    if s.chars().count() > 400 {
        s = s.chars().take(399).collect::<String>() + "…";
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(v: &str, t: f64) -> VariantOutcome {
        VariantOutcome {
            variant: v.into(),
            render_s: Ok(t),
        }
    }

    fn failed(v: &str, e: &str) -> VariantOutcome {
        VariantOutcome {
            variant: v.into(),
            render_s: Err(e.into()),
        }
    }

    #[test]
    fn the_faster_variant_is_chosen_and_a_failed_one_is_left_out() {
        // The faster one, in either order.
        assert_eq!(
            choose_variant(&[ok("llvm_ad_rgb", 1.5), ok("scalar_rgb", 9.0)]),
            Ok(0)
        );
        assert_eq!(
            choose_variant(&[ok("llvm_ad_rgb", 12.0), ok("scalar_rgb", 9.0)]),
            Ok(1)
        );
        // Equal times: the first.
        assert_eq!(choose_variant(&[ok("a", 2.0), ok("b", 2.0)]), Ok(0));
        // Planted: the failed variant would have been "fastest" by any default time of 0;
        // it is left out, and the one that rendered is T.
        let planted = [
            failed("llvm_ad_rgb", "the LLVM backend is inactive"),
            ok("scalar_rgb", 9.0),
        ];
        assert_eq!(choose_variant(&planted), Ok(1));
        assert_eq!(
            planted[0].failure().as_deref(),
            Some("the LLVM backend is inactive")
        );
        assert_eq!(planted[1].failure(), None);
        // A time that is no time counts as a failure, not as the fastest.
        for bad in [f64::NAN, -1.0, f64::NEG_INFINITY] {
            let o = [ok("llvm_ad_rgb", bad), ok("scalar_rgb", 9.0)];
            assert_eq!(choose_variant(&o), Ok(1), "{bad}");
            assert!(o[0].failure().unwrap().contains("no time"));
        }
        // None rendered: an error naming each.
        let err = choose_variant(&[
            failed("llvm_ad_rgb", "no libLLVM"),
            failed("scalar_rgb", "boom"),
        ])
        .unwrap_err();
        assert!(
            err.contains("llvm_ad_rgb: no libLLVM") && err.contains("scalar_rgb: boom"),
            "{err}"
        );
        assert!(choose_variant(&[]).is_err());
    }

    #[test]
    fn a_failure_is_summarised_in_one_line() {
        let aborted = "Mitsuba could not render s.gltf (signal: 6 (SIGABRT)):\n\
                       LLVM ERROR: Cannot select: f32 = fmaximum\n  0x5: i64 = Constant<0>\n\
                       In function: func_6";
        assert_eq!(
            failure_summary(aborted),
            "Mitsuba could not render s.gltf (signal: 6 (SIGABRT)): LLVM ERROR: Cannot select: \
             f32 = fmaximum"
        );
        let refused = "Mitsuba could not render s.gltf (exit status: 1):\nwarning: w\n\
                       error: s.gltf: the variant llvm_ad_rgb does not load: no libLLVM\n";
        assert_eq!(
            failure_summary(refused),
            "Mitsuba could not render s.gltf (exit status: 1): error: s.gltf: the variant \
             llvm_ad_rgb does not load: no libLLVM"
        );
        assert_eq!(failure_summary("one\ntwo\nlast"), "one last");
        assert_eq!(failure_summary("only"), "only");
        assert_eq!(failure_summary(&"x".repeat(1000)).chars().count(), 400);
    }
}
