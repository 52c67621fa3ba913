//! meshwalk's demo campus: a deterministic, generated university campus in the spirit
//! of the paper's (§4: a walkthrough of buildings, trees and lawns), so `meshwalk demo`
//! needs nothing outside the repository.
//!
//! Twelve named buildings (the Library alone about 20,000 triangles, like the paper's
//! library model) with storeys, recessed framed windows on every façade, doors in
//! doorways, entrance steps, and flat, gabled or vaulted roofs; roads, paths, a plaza
//! with a fountain, lawns, a lake with a stone bank, a raised terrace with a flight of
//! steps, a campus wall with a gate, street lamps, benches and several hundred trees:
//! about 1.3 million triangles at the default detail, generated in well under a second
//! (release build). Every building is a closed solid.
//!
//! ```
//! use meshwalk_campus::{generate, CampusOptions};
//!
//! let campus = generate(&CampusOptions { detail: 0.05, ..CampusOptions::default() });
//! let library = campus.scene.objects.iter().find(|o| o.name == "Library").unwrap();
//! assert!(library.description.as_deref().unwrap().contains("reading rooms"));
//! assert_eq!(campus.eye_height_m, 1.6);
//! ```
//!
//! Frame: x east, y up, z south (−z is north), metres; the scene origin is zero and
//! sits at the centre of the central plaza, on the ground. Each object carries a
//! `kind` property ([`kind`]) so later stages can tell buildings from trees.

mod buffer;
mod building;
mod facade;
mod grounds;
mod palette;
mod plan;
mod rng;
mod roof;
mod shapes;
mod stairs;
mod terrain;
mod trees;

use meshwalk_geom::DVec3;
use meshwalk_mesh::{Origin, Scene, SceneBuilder};

use crate::rng::Rng;

/// The seed the demo uses unless told otherwise.
pub const DEFAULT_SEED: u64 = 0x5A4A_5554_2017;

/// Eye height of the walker above the ground, metres (the paper's H_p).
pub const EYE_HEIGHT_M: f64 = 1.6;

/// Values of the `kind` property every campus object carries.
pub mod kind {
    /// A building: a closed solid with façades, doors and a roof.
    pub const BUILDING: &str = "building";
    /// A flight of steps; its `riser_m` and `tread_m` properties give its step.
    pub const STAIRS: &str = "stairs";
    /// A road or path surface.
    pub const ROAD: &str = "road";
    /// A paved square, forecourt or terrace.
    pub const PLAZA: &str = "plaza";
    /// The lawns: the ground itself, in tiles.
    pub const LAWN: &str = "lawn";
    /// The lake's water surface.
    pub const WATER: &str = "water";
    /// A wall, a bank, a gate: something to walk against.
    pub const WALL: &str = "wall";
    /// A group of trees.
    pub const TREES: &str = "trees";
    /// Lamps, benches, a fountain.
    pub const FURNITURE: &str = "furniture";
}

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CampusOptions {
    /// Seeds tree placement and shapes; the same seed gives the same bytes.
    pub seed: u64,
    /// Scales the number of trees and the tessellation of curved things and of the
    /// ground; 1 is the demo (about 1.3 M triangles). Below ½ windows lose their frames
    /// (for fast tests); buildings keep their layout at every detail. Held to
    /// [`MIN_DETAIL`]..=[`MAX_DETAIL`]; NaN is the demo's 1.
    pub detail: f64,
}

/// The lowest campus detail: a few trees, coarse curves.
pub const MIN_DETAIL: f64 = 0.01;

/// The highest campus detail: about four times the demo's triangles.
pub const MAX_DETAIL: f64 = 4.0;

impl Default for CampusOptions {
    fn default() -> Self {
        CampusOptions {
            seed: DEFAULT_SEED,
            detail: 1.0,
        }
    }
}

/// Where the model's origin is on Earth and which way its axes point, so a GPS fix
/// (WGS84) maps to model coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Georeference {
    /// WGS84 latitude of the model origin, degrees north.
    pub latitude_deg: f64,
    /// WGS84 longitude of the model origin, degrees east.
    pub longitude_deg: f64,
    /// Height of the model origin above the WGS84 ellipsoid, metres.
    pub altitude_m: f64,
    /// Clockwise angle from true north to the model's −z axis, degrees; the model's +x
    /// axis then points `heading_deg` clockwise from east, and +y is up.
    pub heading_deg: f64,
}

/// The campus site: west Hangzhou, by Zhejiang University of Technology's Pingfeng
/// campus (the paper's authors' university), 30.2295° N, 120.0392° E. The altitude is
/// plausible rather than surveyed: ground a few metres above sea level plus the local
/// geoid height. The campus grid is turned 8° clockwise from north, as real campus
/// grids rarely follow the meridian, so a viewer that forgets the heading shows it.
pub const GEOREFERENCE: Georeference = Georeference {
    latitude_deg: 30.2295,
    longitude_deg: 120.0392,
    altitude_m: 12.0,
    heading_deg: 8.0,
};

/// A generated campus: the scene and what a walkthrough needs to start in it.
#[derive(Clone, Debug)]
pub struct Campus {
    /// The objects, materials and frame (origin zero, metres, Y up).
    pub scene: Scene,
    /// Where the model is on Earth.
    pub georeference: Georeference,
    /// The walker's feet at the start, in the scene frame: on the plaza, facing the
    /// Library.
    pub spawn: DVec3,
    /// The direction the walker first faces, clockwise from the model's −z axis, degrees.
    pub spawn_heading_deg: f64,
    /// Eye height above the feet, metres.
    pub eye_height_m: f64,
    /// Height of the open ground (the lawns), metres in the scene frame.
    pub ground_height_m: f64,
}

/// Generates the campus; the same options always give the same scene, bit for bit.
#[must_use]
pub fn generate(options: &CampusOptions) -> Campus {
    let detail = if options.detail.is_nan() {
        1.0
    } else {
        options.detail.clamp(MIN_DETAIL, MAX_DETAIL)
    };
    let rng = Rng::new(options.seed);
    let mut builder = SceneBuilder {
        materials: palette::materials(),
        ..SceneBuilder::default()
    };
    let mut entrances = Vec::new();
    let mut footprints = Vec::new();
    for spec in plan::buildings() {
        let built = spec.build(detail);
        entrances.push((built.entrance_foot, built.entrance_out, spec.door_m));
        footprints.push(spec.footprint());
        builder.objects.extend(built.objects);
    }
    let (grounds, paved) = grounds::build(&entrances, detail, &rng.fork(1));
    builder.objects.extend(grounds);
    let clearance = trees::Clearance {
        paved: &paved,
        buildings: &footprints,
    };
    builder
        .objects
        .extend(trees::build(detail, &rng.fork(2), &clearance));
    builder.objects.extend(terrain::build(detail));
    let scene = builder.finish(Origin::Fixed(DVec3::ZERO));
    Campus {
        scene,
        georeference: GEOREFERENCE,
        spawn: grounds::SPAWN,
        spawn_heading_deg: 0.0,
        eye_height_m: EYE_HEIGHT_M,
        ground_height_m: terrain::GROUND_HEIGHT_M,
    }
}
