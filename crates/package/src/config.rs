//! `scene.toml`: what the model files cannot say — names and descriptions for their
//! objects, where the scene is on Earth, where the walker starts, and how the LODs are
//! made.
//!
//! ```toml
//! up = "z"                      # the sources' up axis (default y)
//! meters_per_unit = 0.01        # the sources' unit (default: what the loader found)
//! lod_ratios = [0.5, 0.25, 0.1] # triangles kept per level, of full detail
//! eye_height_m = 1.7
//!
//! [georeference]                # origin is a source-frame point (default 0, 0, 0):
//!                               # the sources' own coordinates, before `up` turns them
//! latitude_deg = 30.5119
//! longitude_deg = 114.4136
//! altitude_m = 25.0
//! heading_deg = 0.0
//! origin = [0.0, 0.0, 0.0]
//!
//! [spawn]                       # the feet, source frame
//! position = [0.0, 0.0, 40.0]
//! yaw_deg = 0.0
//!
//! [simplify]                    # how the levels are made; as `meshwalk simplify`'s
//! placement = "endpoint"        # options of the same names, whose defaults these are
//! feature_weight = 6.0
//! inner_feature_weight = 1.0
//! crease_angle_deg = 40.0
//! uv_weight = 0.0               # e.g. 0.1 to keep textures steadier
//! strict_orientation = false    # true: no face shows its back (1.4–3.0 times the time)
//!
//! [objects."Library"]           # keyed by the source's object name
//! name = "University Library"
//! description = "Six floors; open 8:00-22:00"
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use meshwalk_simplify::{Placement, SimplifyOptions};
use serde::{Deserialize, Serialize};

/// The file name `meshwalk build` looks for in input folders.
pub const SCENE_FILE: &str = "scene.toml";

/// The contents of a `scene.toml`; every field is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// The sources' up axis: `y` or `z`.
    pub up: Option<UpName>,
    /// Metres per source unit, replacing what the loaders found.
    pub meters_per_unit: Option<f64>,
    /// Fraction of full-detail triangles each level keeps, finest first.
    pub lod_ratios: Option<Vec<f32>>,
    /// H_p, metres.
    pub eye_height_m: Option<f32>,
    /// Where the scene is on Earth.
    pub georeference: Option<GeoConfig>,
    /// Where the walker starts.
    pub spawn: Option<SpawnConfig>,
    /// How the levels are simplified.
    pub simplify: Option<SimplifyConfig>,
    /// Names and descriptions, keyed by the source's object name.
    #[serde(default)]
    pub objects: BTreeMap<String, ObjectConfig>,
}

/// An up axis as `scene.toml` spells it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpName {
    /// Y up.
    Y,
    /// Z up.
    Z,
}

/// `[georeference]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoConfig {
    /// Degrees north.
    pub latitude_deg: f64,
    /// Degrees east.
    pub longitude_deg: f64,
    /// Ellipsoidal height, metres.
    #[serde(default)]
    pub altitude_m: f64,
    /// Azimuth of the model's −Z axis, degrees clockwise from north.
    #[serde(default)]
    pub heading_deg: f64,
    /// The source-frame point at that position.
    #[serde(default, deserialize_with = "three_coordinates")]
    pub origin: [f64; 3],
}

/// `[spawn]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpawnConfig {
    /// The feet, source frame.
    #[serde(deserialize_with = "three_coordinates")]
    pub position: [f64; 3],
    /// View direction, degrees clockwise seen from above, from −Z.
    #[serde(default)]
    pub yaw_deg: f32,
}

/// `[simplify]`: the simplifier's options for every LOD step, each as the `meshwalk
/// simplify` option of the same name (the crease angle in degrees), its default where
/// absent. The targets are the LOD ratios.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimplifyConfig {
    /// Where a collapsed edge's vertex goes.
    pub placement: Option<PlacementName>,
    /// W_a, for outline (boundary, non-manifold) edges.
    pub feature_weight: Option<f32>,
    /// For creases, material borders and UV / normal seams.
    pub inner_feature_weight: Option<f32>,
    /// Dihedral angle above which an edge is a crease.
    pub crease_angle_deg: Option<f32>,
    /// Weight of the texture slide in a collapse's cost.
    pub uv_weight: Option<f32>,
    /// Whether every changed face must face the way the nearest original face does.
    pub strict_orientation: Option<bool>,
}

/// A placement as `scene.toml` spells it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlacementName {
    /// Onto an endpoint (half-edge collapse).
    Endpoint,
    /// To the point of least quadric error.
    Optimal,
}

impl SimplifyConfig {
    /// The simplifier's options these give (the target is each step's own).
    pub fn options(&self) -> SimplifyOptions {
        let defaults = SimplifyOptions::default();
        SimplifyOptions {
            placement: match self.placement {
                Some(PlacementName::Optimal) => Placement::Optimal,
                Some(PlacementName::Endpoint) => Placement::Endpoint,
                None => defaults.placement,
            },
            feature_weight: self.feature_weight.unwrap_or(defaults.feature_weight),
            inner_feature_weight: (self.inner_feature_weight)
                .unwrap_or(defaults.inner_feature_weight),
            crease_angle_deg: self.crease_angle_deg.unwrap_or(defaults.crease_angle_deg),
            uv_weight: self.uv_weight.unwrap_or(defaults.uv_weight),
            strict_orientation: (self.strict_orientation).unwrap_or(defaults.strict_orientation),
            ..defaults
        }
    }
}

/// `[objects."source name"]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    /// The name to show instead of the source's.
    pub name: Option<String>,
    /// The description to show.
    pub description: Option<String>,
}

/// A `scene.toml` that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// It could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// It is not valid TOML or has fields this version does not know.
    #[error("{path}:{line}: column {column}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// Where, from 1.
        line: usize,
        /// Where on the line, in characters from 1.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A value out of range.
    #[error("{path}{line}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// `:LINE` of the value, or empty where it cannot be found.
        line: String,
        /// What is wrong.
        message: String,
    },
}

impl SceneConfig {
    /// Reads and checks `path`.
    pub fn read(path: &Path) -> Result<SceneConfig, ConfigError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: name.clone(),
            source,
        })?;
        Self::parse(&text, &name)
    }

    /// Parses and checks `text`; `name` names it in errors.
    pub fn parse(text: &str, name: &str) -> Result<SceneConfig, ConfigError> {
        let config: SceneConfig = toml::from_str(text).map_err(|e| {
            // The parser's own message spans several lines (the line quoted, a caret
            // under the place); one line that names the place says the same.
            let at = e.span().map_or(0, |span| span.start.min(text.len()));
            let before = text.get(..at).unwrap_or_default();
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            ConfigError::Parse {
                path: name.into(),
                line: before.matches('\n').count() + 1,
                column: before[line_start..].chars().count() + 1,
                message: e.message().trim_end().replace('\n', " "),
            }
        })?;
        config
            .check()
            .map_err(|(field, message)| ConfigError::Invalid {
                path: name.into(),
                line: line_of(text, field).map_or_else(String::new, |n| format!(":{n}")),
                message,
            })?;
        Ok(config)
    }

    /// Checks the values TOML took; a refusal names the field (as [`line_of`] takes
    /// it) whose line the error gives.
    fn check(&self) -> Result<(), (&'static str, String)> {
        if let Some(m) = self.meters_per_unit {
            if !(MIN_METERS_PER_UNIT..=MAX_METERS_PER_UNIT).contains(&m) {
                let message = format!(
                    "meters_per_unit is {}, expected 1e-6 (a micrometre) to 1e6 (a thousand \
                     kilometres)",
                    number(m)
                );
                return Err(("meters_per_unit", message));
            }
        }
        if let Some(h) = self.eye_height_m {
            if !(h > 0.0 && h <= MAX_EYE_HEIGHT_M) {
                let message = format!(
                    "eye_height_m is {}, expected a height above 0 and up to {MAX_EYE_HEIGHT_M} m",
                    number(h)
                );
                return Err(("eye_height_m", message));
            }
        }
        if let Some(ratios) = &self.lod_ratios {
            check_lod_ratios(ratios).map_err(|e| ("lod_ratios", e))?;
        }
        if let Some(geo) = &self.georeference {
            let field = if (-90.0..=90.0).contains(&geo.latitude_deg) {
                "georeference.longitude_deg"
            } else {
                "georeference.latitude_deg"
            };
            if !(-90.0..=90.0).contains(&geo.latitude_deg)
                || !(-180.0..=180.0).contains(&geo.longitude_deg)
            {
                let message = format!(
                    "georeference ({}, {}) is not a latitude and longitude in degrees",
                    geo.latitude_deg, geo.longitude_deg
                );
                return Err((field, message));
            }
            if !geo.altitude_m.is_finite() {
                return Err((
                    "georeference.altitude_m",
                    "georeference altitude_m must be finite".into(),
                ));
            }
            if !geo.heading_deg.is_finite() {
                return Err((
                    "georeference.heading_deg",
                    "georeference heading_deg must be finite".into(),
                ));
            }
            check_point("[georeference] origin", geo.origin)
                .map_err(|e| ("georeference.origin", e))?;
        }
        if let Some(simplify) = &self.simplify {
            simplify
                .options()
                .check()
                .map_err(|e| ("[simplify]", format!("[simplify]: {e}")))?;
        }
        if let Some(spawn) = &self.spawn {
            check_point("[spawn] position", spawn.position).map_err(|e| ("spawn.position", e))?;
            if !spawn.yaw_deg.is_finite() {
                let message = format!("[spawn] yaw_deg is {}, expected degrees", spawn.yaw_deg);
                return Err(("spawn.yaw_deg", message));
            }
        }
        Ok(())
    }
}

/// The line (from 1) that sets `field` in `text`: `key` at the top level, `table.key`
/// within `[table]`, or `[table]` for the table's header. `None` where it is set some
/// other way (an inline table, a dotted key), and the error names no line.
fn line_of(text: &str, field: &str) -> Option<usize> {
    let (table, key) = match field.strip_prefix('[').and_then(|f| f.strip_suffix(']')) {
        Some(header) => (header, ""),
        None => field.rsplit_once('.').unwrap_or(("", field)),
    };
    let mut current = "";
    for (index, line) in text.lines().enumerate() {
        let line = line.trim();
        if let Some(header) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            current = header.trim();
            if key.is_empty() && current == table {
                return Some(index + 1);
            }
            continue;
        }
        let name = line.split('=').next().unwrap_or_default().trim();
        if !key.is_empty() && current == table && name == key && line.contains('=') {
            return Some(index + 1);
        }
    }
    None
}

/// A point as exactly three numbers: an array of five was taken as its first three.
fn three_coordinates<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let values = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(values.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(values.len(), &"3 coordinates"))
}

/// The units `meters_per_unit` may name. Far outside, the model's f32 coordinates
/// overflow or vanish (1e30 wrote nulls into the manifest; 1e-300 made every vertex 0).
const MIN_METERS_PER_UNIT: f64 = 1e-6;
const MAX_METERS_PER_UNIT: f64 = 1e6;

/// The highest eye a walker may have, metres: a tower's lookout, not an aircraft.
const MAX_EYE_HEIGHT_M: f32 = 1000.0;

/// The farthest a point of `scene.toml` may lie from the source origin, in source
/// units: at any unit allowed, still well inside f32 once in metres (1e300 went into
/// the manifest as null).
const MAX_COORDINATE: f64 = 1e12;

/// `x` as a person reads it: plainly at the sizes numbers usually have, in scientific
/// notation far from them (1e-300 printed as 300 digits).
fn number<T: Copy + Into<f64> + std::fmt::Display + std::fmt::LowerExp>(x: T) -> String {
    let value: f64 = x.into();
    if value == 0.0 || (1e-4..1e7).contains(&value.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `point` (named `what`) as a point of the source frame: finite and within
/// [`MAX_COORDINATE`].
fn check_point(what: &str, point: [f64; 3]) -> Result<(), String> {
    if point.iter().all(|c| c.abs() <= MAX_COORDINATE) {
        Ok(())
    } else {
        let [x, y, z] = point.map(number);
        Err(format!(
            "{what} ({x}, {y}, {z}) is not a point within {MAX_COORDINATE:e} units of the origin"
        ))
    }
}

/// LOD ratios must be in (0, 1) and strictly decreasing, finest first: each level is
/// simplified from the one before.
pub fn check_lod_ratios(ratios: &[f32]) -> Result<(), String> {
    if ratios
        .iter()
        .any(|r| !(r.is_finite() && *r > 0.0 && *r < 1.0))
    {
        return Err(format!(
            "LOD ratios {ratios:?}: each must be above 0 and below 1"
        ));
    }
    if ratios.windows(2).any(|w| w[1] >= w[0]) {
        return Err(format!("LOD ratios {ratios:?} must decrease, finest first"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_example_parses() {
        let doc = include_str!("config.rs");
        let example: String = doc
            .lines()
            .skip_while(|l| !l.starts_with("//! ```toml"))
            .skip(1)
            .take_while(|l| !l.starts_with("//! ```"))
            .map(|l| l.trim_start_matches("//!").trim_start_matches(' '))
            .collect::<Vec<_>>()
            .join("\n");
        let config = SceneConfig::parse(&example, "example").unwrap();
        assert_eq!(config.up, Some(UpName::Z));
        assert_eq!(config.lod_ratios, Some(vec![0.5, 0.25, 0.1]));
        assert_eq!(
            config.objects["Library"].name.as_deref(),
            Some("University Library")
        );
        assert_eq!(config.spawn.unwrap().position, [0.0, 0.0, 40.0]);
        // The example spells out the defaults.
        assert_eq!(
            config.simplify.unwrap().options(),
            SimplifyOptions::default()
        );
    }

    #[test]
    fn simplify_settings_reach_the_options_and_bad_ones_are_refused() {
        let config = SceneConfig::parse(
            "[simplify]\nplacement = \"optimal\"\nuv_weight = 0.1\nstrict_orientation = true",
            "s",
        )
        .unwrap();
        let options = config.simplify.unwrap().options();
        assert_eq!(options.placement, Placement::Optimal);
        assert_eq!(options.uv_weight, 0.1);
        assert!(options.strict_orientation);
        assert_eq!(
            options.feature_weight,
            SimplifyOptions::default().feature_weight
        );
        let error = SceneConfig::parse("[simplify]\nfeature_weight = 0.5", "c/scene.toml")
            .unwrap_err()
            .to_string();
        assert_eq!(
            error,
            "c/scene.toml:1: [simplify]: feature weight is 0.5, expected a finite number ≥ 1"
        );
        let error = SceneConfig::parse("[simplify]\nratio = 0.5", "d").unwrap_err();
        assert!(error.to_string().contains("unknown field"), "{error}");
    }

    /// Values TOML takes but the package cannot hold: each refused in a line naming the
    /// field (1e300 and 1e30 had gone into the manifest as null, 1e-300 made every
    /// vertex 0).
    #[test]
    fn values_past_what_the_package_holds_are_refused() {
        for (text, expected) in [
            (
                "meters_per_unit = 1e30",
                "meters_per_unit is 1e30, expected 1e-6 (a micrometre) to 1e6",
            ),
            (
                "meters_per_unit = 1e-300",
                "meters_per_unit is 1e-300, expected",
            ),
            (
                "eye_height_m = 1e30",
                "eye_height_m is 1e30, expected a height above 0",
            ),
            (
                "[spawn]\nposition = [1e300, 0, 0]",
                "[spawn] position (1e300, 0, 0) is not a point within 1e12 units",
            ),
            (
                "[spawn]\nposition = [0.1, 0.2, 0.3, 99.0, 5]",
                "scene.toml:2: column 12: invalid length 5, expected 3 coordinates",
            ),
            (
                "[spawn]\nposition = [nan, 0, 0]",
                "[spawn] position (NaN, 0, 0) is not a point",
            ),
            (
                "[georeference]\nlatitude_deg = 1\nlongitude_deg = 2\norigin = [0, 1e40, 0]",
                "[georeference] origin (0, 1e40, 0) is not a point",
            ),
        ] {
            let error = SceneConfig::parse(text, "s/scene.toml")
                .unwrap_err()
                .to_string();
            assert!(error.starts_with("s/scene.toml:"), "{error}");
            assert!(error.contains(expected), "{text}: {error}");
        }
        // Each names its line, the table's where the value is its own.
        let line = |text: &str| {
            let error = SceneConfig::parse(text, "s").unwrap_err().to_string();
            error.split(':').nth(1).unwrap_or_default().to_string()
        };
        assert_eq!(line("up = \"y\"\neye_height_m = 0\n"), "2");
        assert_eq!(
            line("[spawn]\nyaw_deg = 1\nposition = [1e300, 0, 0]\n"),
            "3"
        );
        assert_eq!(
            line("lod_ratios = [0.5]\n[simplify]\nuv_weight = -1\n"),
            "2"
        );
        let inline = SceneConfig::parse("spawn = { position = [1e300, 0, 0] }", "s");
        assert!(inline.unwrap_err().to_string().starts_with("s: [spawn]"));
    }

    #[test]
    fn unknown_fields_and_bad_ratios_are_refused_with_the_file_name() {
        let error = SceneConfig::parse("colour = 3", "a/scene.toml").unwrap_err();
        assert!(
            error
                .to_string()
                .starts_with("a/scene.toml:1: column 1: unknown field `colour`"),
            "{error}"
        );
        // One line that names the place, not the parser's quoted line and caret.
        let error = SceneConfig::parse("up = \"z\"\neye_height_m = \"tall\"", "e/scene.toml")
            .unwrap_err()
            .to_string();
        assert_eq!(error.lines().count(), 1, "{error}");
        assert!(
            error.starts_with("e/scene.toml:2: column 16: invalid type: string \"tall\""),
            "{error}"
        );
        let error = SceneConfig::parse("lod_ratios = [0.2, 0.5]", "b").unwrap_err();
        assert!(error.to_string().contains("must decrease"), "{error}");
    }
}
