//! The run configuration: the TOML file shared by `pingpong-sim --config FILE` and
//! `python -m pingpong … --config FILE` (`pingpong._core.parse_config`); `docs/config.md`.
//!
//! ```toml
//! [sim]                 # the simulated world
//! noise_mm = 2.0        # camera noise σ per axis, mm, in [0, 500]
//! drop = 0.01           # probability that a camera frame is dropped, in [0, 1]
//! outliers = 0.005      # probability that a delivered frame is an outlier, in [0, 1]
//! seed = 0              # the run's seed, an integer ≥ 0
//!
//! [strategy]            # the controller's strike strategy
//! name = "fuzzy"        # "fuzzy" | "fixed-height" | "virtual-plane"
//! height_m = 0.22       # the fixed-height plane, m, frame M, in [0.05, 1]
//! plane_y_m = 0.2       # the virtual plane's Y, m, frame M, in [-1, 3]
//!
//! [demo]
//! limit = 300           # number of real rally states of the Python demo, integer ≥ 1
//! ```
//!
//! Every section and key is optional (missing ones take the defaults above, which are the
//! world's and the controller's); an unknown section or key, a wrong type or an
//! out-of-range value is a [`RunConfigError`] that names the key (`sim.noise_mm`). This one
//! parser and its validation serve both the Rust CLI and the Python package.

use serde::{Deserialize, Serialize};

use pingpong_core::strike::{DEFAULT_STRIKE_HEIGHT_M, Strategy};

use crate::SimConfig;

/// Accepted camera noise σ per axis, mm (`sim.noise_mm`).
pub const NOISE_MM_RANGE: (f64, f64) = (0.0, 500.0);
/// Accepted probabilities (`sim.drop`, `sim.outliers`).
pub const PROBABILITY_RANGE: (f64, f64) = (0.0, 1.0);
/// Accepted fixed-height planes, m, frame M (`strategy.height_m`).
pub const HEIGHT_M_RANGE: (f64, f64) = (0.05, 1.0);
/// Accepted virtual-plane Y, m, frame M (`strategy.plane_y_m`).
pub const PLANE_Y_M_RANGE: (f64, f64) = (-1.0, 3.0);
/// The virtual plane's default Y, m, frame M.
pub const DEFAULT_PLANE_Y_M: f64 = 0.2;
/// The Python demo's default number of real rally states.
pub const DEFAULT_DEMO_LIMIT: u64 = 300;

/// The sections and their keys, in file order (for messages and the Python side).
pub const SECTIONS: [(&str, &[&str]); 3] = [
    ("sim", &["noise_mm", "drop", "outliers", "seed"]),
    ("strategy", &["name", "height_m", "plane_y_m"]),
    ("demo", &["limit"]),
];

/// A whole run configuration; `RunConfig::default()` is what an empty file gives.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// `[sim]`: the simulated world.
    pub sim: SimSection,
    /// `[strategy]`: the controller's strike strategy.
    pub strategy: StrategySection,
    /// `[demo]`: the Python demo (the Rust CLI does not use it).
    pub demo: DemoSection,
}

/// `[sim]`: the simulated camera and the run's seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSection {
    /// Camera noise σ per axis, mm, in [0, 500].
    pub noise_mm: f64,
    /// Probability that a camera frame is dropped, in [0, 1].
    pub drop: f64,
    /// Probability that a delivered frame is an outlier, in [0, 1].
    pub outliers: f64,
    /// The run's seed (each trial's world is seeded from it and the trial's index).
    pub seed: u64,
}

impl Default for SimSection {
    /// The world's camera ([`crate::config::VisionConfig`]) and seed 0.
    fn default() -> Self {
        let v = SimConfig::default().vision;
        Self {
            noise_mm: v.noise_sigma_m[0] * 1e3,
            drop: v.drop_probability,
            outliers: v.outlier_probability,
            seed: 0,
        }
    }
}

/// The strike strategies by their file (and CLI) names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StrategyName {
    /// Su's two-stage fuzzy decision.
    #[default]
    Fuzzy,
    /// The first rising crossing of a fixed height after the bounce.
    FixedHeight,
    /// The crossing of a vertical plane Y_M = const after the bounce.
    VirtualPlane,
}

impl StrategyName {
    /// All names, in the order of the docs.
    pub const ALL: [StrategyName; 3] = [
        StrategyName::Fuzzy,
        StrategyName::FixedHeight,
        StrategyName::VirtualPlane,
    ];

    /// The name as written in the file.
    pub const fn as_str(self) -> &'static str {
        match self {
            StrategyName::Fuzzy => "fuzzy",
            StrategyName::FixedHeight => "fixed-height",
            StrategyName::VirtualPlane => "virtual-plane",
        }
    }
}

/// `[strategy]`: which strategy and the parameters of the plane strategies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StrategySection {
    /// The strategy.
    pub name: StrategyName,
    /// The fixed-height plane, m, frame M, in [0.05, 1].
    pub height_m: f64,
    /// The virtual plane's Y, m, frame M, in [-1, 3].
    pub plane_y_m: f64,
}

impl Default for StrategySection {
    fn default() -> Self {
        Self {
            name: StrategyName::Fuzzy,
            height_m: DEFAULT_STRIKE_HEIGHT_M,
            plane_y_m: DEFAULT_PLANE_Y_M,
        }
    }
}

impl StrategySection {
    /// The controller's strategy `name` with this section's plane parameters.
    pub fn strategy_named(&self, name: StrategyName) -> Strategy<f64> {
        match name {
            StrategyName::Fuzzy => Strategy::default(),
            StrategyName::FixedHeight => Strategy::FixedHeight { z_m: self.height_m },
            StrategyName::VirtualPlane => Strategy::VirtualPlane {
                y_m: self.plane_y_m,
            },
        }
    }
}

/// `[demo]`: the Python demo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoSection {
    /// Number of real rally states, ≥ 1.
    pub limit: u64,
}

impl Default for DemoSection {
    fn default() -> Self {
        Self {
            limit: DEFAULT_DEMO_LIMIT,
        }
    }
}

/// Why a run configuration was refused. Every variant but [`RunConfigError::Syntax`] names
/// the key (`section.key`, or the section alone).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RunConfigError {
    /// Not valid TOML.
    Syntax {
        /// 1-based line and column of the error, when known.
        at: Option<(usize, usize)>,
        /// The parser's message.
        message: String,
    },
    /// A section or key that the configuration does not have (a typo).
    UnknownKey {
        /// `section` or `section.key`.
        key: String,
        /// Where it is, 1-based line and column.
        at: Option<(usize, usize)>,
    },
    /// A value of the wrong type (a string for a number, a float for an integer, a boolean,
    /// an array, an unknown strategy name, a negative seed…).
    InvalidValue {
        /// `section.key` (or `section` when the section is not a table).
        key: String,
        /// What the key takes, e.g. "a number".
        expected: &'static str,
        /// The deserializer's message.
        message: String,
        /// Where it is, 1-based line and column.
        at: Option<(usize, usize)>,
    },
    /// A number outside its range (NaN and ±inf are outside every range).
    OutOfRange {
        /// `section.key`.
        key: &'static str,
        /// The closed range, e.g. "[0, 500]".
        range: &'static str,
        /// The value given.
        value: f64,
    },
}

impl RunConfigError {
    /// The offending key (`section.key` or `section`), `None` for a syntax error.
    pub fn key(&self) -> Option<&str> {
        match self {
            RunConfigError::Syntax { .. } => None,
            RunConfigError::UnknownKey { key, .. } | RunConfigError::InvalidValue { key, .. } => {
                Some(key)
            }
            RunConfigError::OutOfRange { key, .. } => Some(key),
        }
    }
}

fn fmt_at(f: &mut core::fmt::Formatter<'_>, at: &Option<(usize, usize)>) -> core::fmt::Result {
    match at {
        Some((l, c)) => write!(f, " (line {l}, column {c})"),
        None => Ok(()),
    }
}

impl core::fmt::Display for RunConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RunConfigError::Syntax { at, message } => {
                write!(f, "invalid TOML")?;
                fmt_at(f, at)?;
                write!(f, ": {message}")
            }
            RunConfigError::UnknownKey { key, at } => {
                match key.split_once('.') {
                    None => write!(f, "unknown section {key}")?,
                    Some(_) => write!(f, "unknown key {key}")?,
                }
                fmt_at(f, at)?;
                match key.split_once('.') {
                    None => {
                        let names: Vec<&str> = SECTIONS.iter().map(|(s, _)| *s).collect();
                        write!(f, "; sections are {}", names.join(", "))
                    }
                    Some((section, _)) => match SECTIONS.iter().find(|(s, _)| *s == section) {
                        Some((s, keys)) => write!(f, "; keys of [{s}] are {}", keys.join(", ")),
                        None => Ok(()),
                    },
                }
            }
            RunConfigError::InvalidValue {
                key,
                expected,
                message,
                at,
            } => {
                write!(f, "{key} must be {expected}")?;
                fmt_at(f, at)?;
                write!(f, ": {message}")
            }
            RunConfigError::OutOfRange { key, range, value } => {
                write!(f, "{key} must be in {range}, got {value}")
            }
        }
    }
}

impl std::error::Error for RunConfigError {}

/// What each key takes, for messages.
fn expected_of(key: &str) -> &'static str {
    match key {
        "sim" | "strategy" | "demo" => "a table",
        "sim.seed" => "an integer in [0, 2^64)",
        "demo.limit" => "an integer >= 1",
        "strategy.name" => "one of fuzzy, fixed-height, virtual-plane",
        _ => "a number",
    }
}

/// 1-based line and column of byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn check_range(
    x: f64,
    (lo, hi): (f64, f64),
    key: &'static str,
    range: &'static str,
) -> Result<(), RunConfigError> {
    // `contains` is false for NaN.
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(RunConfigError::OutOfRange {
            key,
            range,
            value: x,
        })
    }
}

impl RunConfig {
    /// Parses TOML text (missing keys take their defaults) and validates it.
    pub fn from_toml(text: &str) -> Result<Self, RunConfigError> {
        let de = toml::Deserializer::parse(text).map_err(|e| RunConfigError::Syntax {
            at: e.span().map(|s| line_col(text, s.start)),
            message: e.message().trim().to_string(),
        })?;
        let c: RunConfig = serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            let inner = e.into_inner();
            let at = inner.span().map(|s| line_col(text, s.start));
            let message = inner.message().trim().to_string();
            if key.is_empty() || key == "." {
                RunConfigError::Syntax { at, message }
            } else if message.starts_with("unknown field") {
                RunConfigError::UnknownKey { key, at }
            } else {
                RunConfigError::InvalidValue {
                    expected: expected_of(&key),
                    key,
                    message,
                    at,
                }
            }
        })?;
        c.validate()?;
        Ok(c)
    }

    /// The configuration as TOML text (every key), which [`RunConfig::from_toml`] reads back.
    pub fn to_toml(&self) -> String {
        // Plain tables of numbers, strings and integers always serialize.
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every range; the first bad key is the error.
    pub fn validate(&self) -> Result<(), RunConfigError> {
        let s = &self.sim;
        check_range(s.noise_mm, NOISE_MM_RANGE, "sim.noise_mm", "[0, 500]")?;
        check_range(s.drop, PROBABILITY_RANGE, "sim.drop", "[0, 1]")?;
        check_range(s.outliers, PROBABILITY_RANGE, "sim.outliers", "[0, 1]")?;
        let t = &self.strategy;
        check_range(t.height_m, HEIGHT_M_RANGE, "strategy.height_m", "[0.05, 1]")?;
        check_range(
            t.plane_y_m,
            PLANE_Y_M_RANGE,
            "strategy.plane_y_m",
            "[-1, 3]",
        )?;
        if self.demo.limit == 0 {
            return Err(RunConfigError::OutOfRange {
                key: "demo.limit",
                range: "[1, 2^64)",
                value: 0.0,
            });
        }
        Ok(())
    }

    /// The world's configuration: [`SimConfig::default`] with this file's camera.
    pub fn sim_config(&self) -> SimConfig {
        let mut sim = SimConfig::default();
        sim.vision.noise_sigma_m = [self.sim.noise_mm * 1e-3; 3];
        sim.vision.drop_probability = self.sim.drop;
        sim.vision.outlier_probability = self.sim.outliers;
        sim
    }

    /// The controller's strategy named in `[strategy]`.
    pub fn strategy(&self) -> Strategy<f64> {
        self.strategy.strategy_named(self.strategy.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../../config/default.toml");

    fn err(text: &str) -> RunConfigError {
        match RunConfig::from_toml(text) {
            Ok(c) => panic!("{text:?} was accepted as {c:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn the_example_file_is_the_defaults() {
        assert_eq!(RunConfig::from_toml(EXAMPLE), Ok(RunConfig::default()));
        assert_eq!(RunConfig::from_toml(""), Ok(RunConfig::default()));
        let d = RunConfig::default();
        assert_eq!(d.sim.noise_mm, 2.0);
        assert_eq!((d.sim.drop, d.sim.outliers, d.sim.seed), (0.01, 0.005, 0));
        assert_eq!(d.strategy.name, StrategyName::Fuzzy);
        assert_eq!((d.strategy.height_m, d.strategy.plane_y_m), (0.22, 0.2));
        assert_eq!(d.demo.limit, 300);
        // The defaults are the world's: the default file gives the default world.
        assert_eq!(d.sim_config(), SimConfig::default());
    }

    #[test]
    fn values_are_read_and_round_trip() {
        let c = RunConfig::from_toml(
            "[sim]\nnoise_mm = 3\ndrop = 0.1\noutliers = 0.0\nseed = 18446744073709551615\n\
             [strategy]\nname = \"virtual-plane\"\nplane_y_m = -0.5\n[demo]\nlimit = 10\n",
        )
        .expect("valid");
        assert_eq!(c.sim.noise_mm, 3.0); // an integer is accepted for a number
        assert_eq!((c.sim.drop, c.sim.outliers), (0.1, 0.0));
        assert_eq!(c.sim.seed, u64::MAX);
        assert_eq!(c.strategy.name, StrategyName::VirtualPlane);
        assert_eq!(c.strategy.height_m, DEFAULT_STRIKE_HEIGHT_M);
        assert_eq!(c.strategy(), Strategy::VirtualPlane { y_m: -0.5 });
        assert_eq!(c.demo.limit, 10);
        assert_eq!(RunConfig::from_toml(&c.to_toml()), Ok(c.clone()));
        let w = c.sim_config();
        assert_eq!(w.vision.noise_sigma_m, [0.003; 3]);
        assert_eq!(w.vision.drop_probability, 0.1);
        assert!(w.validate().is_ok());
        for n in StrategyName::ALL {
            let text = format!("[strategy]\nname = \"{}\"\n", n.as_str());
            assert_eq!(RunConfig::from_toml(&text).map(|c| c.strategy.name), Ok(n));
        }
    }

    #[test]
    fn unknown_keys_are_named() {
        let e = err("[sim]\nnosie_mm = 1\n");
        assert_eq!(e.key(), Some("sim.nosie_mm"));
        assert!(matches!(
            e,
            RunConfigError::UnknownKey {
                at: Some((2, 1)),
                ..
            }
        ));
        assert_eq!(
            e.to_string(),
            "unknown key sim.nosie_mm (line 2, column 1); keys of [sim] are noise_mm, drop, outliers, seed"
        );
        let e = err("[sims]\n");
        assert_eq!(e.key(), Some("sims"));
        assert!(e.to_string().starts_with("unknown section sims"), "{e}");
        assert_eq!(err("[demo]\nlimits = 4\n").key(), Some("demo.limits"));
        assert_eq!(err("strategy.nam = 'x'\n").key(), Some("strategy.nam"));
    }

    #[test]
    fn wrong_types_are_named() {
        for (text, key) in [
            ("[sim]\nnoise_mm = 'a'\n", "sim.noise_mm"),
            ("[sim]\nnoise_mm = true\n", "sim.noise_mm"),
            ("[sim]\ndrop = [0.1]\n", "sim.drop"),
            ("[sim]\noutliers = 1979-05-27\n", "sim.outliers"),
            ("[sim]\nseed = 1.0\n", "sim.seed"),
            ("[sim]\nseed = -1\n", "sim.seed"),
            ("[strategy]\nname = 'lob'\n", "strategy.name"),
            ("[strategy]\nname = 3\n", "strategy.name"),
            ("[strategy]\nplane_y_m = {a = 1}\n", "strategy.plane_y_m"),
            ("[demo]\nlimit = '4'\n", "demo.limit"),
            ("[demo]\nlimit = 4.0\n", "demo.limit"),
            ("sim = 3\n", "sim"),
        ] {
            let e = err(text);
            assert!(
                matches!(e, RunConfigError::InvalidValue { .. }),
                "{text:?}: {e:?}"
            );
            assert_eq!(e.key(), Some(key), "{text:?}: {e}");
            assert!(e.to_string().starts_with(&format!("{key} must be ")), "{e}");
        }
        let e = err("[sim]\nseed = 1.5\n");
        assert!(
            e.to_string()
                .starts_with("sim.seed must be an integer in [0, 2^64) (line 2, column 8)"),
            "{e}"
        );
    }

    #[test]
    fn out_of_range_values_are_named() {
        for (text, key) in [
            ("[sim]\nnoise_mm = 501\n", "sim.noise_mm"),
            ("[sim]\nnoise_mm = -0.001\n", "sim.noise_mm"),
            ("[sim]\nnoise_mm = nan\n", "sim.noise_mm"),
            ("[sim]\ndrop = 1.5\n", "sim.drop"),
            ("[sim]\ndrop = inf\n", "sim.drop"),
            ("[sim]\noutliers = -0.1\n", "sim.outliers"),
            ("[strategy]\nheight_m = 2\n", "strategy.height_m"),
            ("[strategy]\nheight_m = 0.04\n", "strategy.height_m"),
            ("[strategy]\nplane_y_m = -inf\n", "strategy.plane_y_m"),
            ("[demo]\nlimit = 0\n", "demo.limit"),
        ] {
            let e = err(text);
            assert!(
                matches!(e, RunConfigError::OutOfRange { .. }),
                "{text:?}: {e:?}"
            );
            assert_eq!(e.key(), Some(key), "{text:?}");
        }
        assert_eq!(
            err("[sim]\ndrop = 1.5\n").to_string(),
            "sim.drop must be in [0, 1], got 1.5"
        );
        // The bounds themselves are accepted.
        let c = RunConfig::from_toml(
            "[sim]\nnoise_mm = 500\ndrop = 1\noutliers = 0\n[strategy]\nheight_m = 0.05\nplane_y_m = 3\n[demo]\nlimit = 1\n",
        );
        assert!(c.is_ok(), "{c:?}");
    }

    #[test]
    fn syntax_errors_have_a_place() {
        let e = err("[sim]\nnoise_mm = \n");
        assert!(
            matches!(
                e,
                RunConfigError::Syntax {
                    at: Some((2, _)),
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(e.key(), None);
        assert!(e.to_string().starts_with("invalid TOML (line 2,"), "{e}");
        assert!(matches!(err("[sim\n"), RunConfigError::Syntax { .. }));
        // A key given twice is a TOML error too.
        assert!(matches!(
            err("[sim]\nseed = 1\nseed = 2\n"),
            RunConfigError::Syntax { .. }
        ));
    }
}
