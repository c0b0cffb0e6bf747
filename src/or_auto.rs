//! `auto` beside an option's values: the default that measured best for the method (or the
//! device), resolved where that is known.

/// An option's value, or `auto`: the method's default, chosen by equal-time measurement
/// (`--light-sampler`, `--candidates`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrAuto<T> {
    Auto,
    Value(T),
}

impl<T> OrAuto<T> {
    /// The value given, else `auto`.
    pub fn or(self, auto: T) -> T {
        match self {
            OrAuto::Auto => auto,
            OrAuto::Value(v) => v,
        }
    }
}

impl<T: std::str::FromStr> std::str::FromStr for OrAuto<T>
where
    T::Err: std::fmt::Display,
{
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(OrAuto::Auto),
            _ => s
                .parse::<T>()
                .map(OrAuto::Value)
                .map_err(|e| format!("{e}, or auto")),
        }
    }
}
