use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use meshwalk_io::printable;
use meshwalk_mesh::{topology_stats, Scene, TextureSource, TopologyStats};
use serde::Serialize;

use crate::load_args::LoadArgs;

/// `meshwalk info FILE...`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Models to describe (.obj, .3ds, .gltf, .glb, .ply).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print one JSON document per file instead of text.
    #[arg(long)]
    pub json: bool,
    /// List every object, not only the first 20.
    #[arg(long)]
    pub all: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// What `info` reports; its JSON form is a stable interface for scripts.
#[derive(Serialize)]
struct Report {
    file: String,
    objects: usize,
    triangles: usize,
    vertices: usize,
    /// Scene-frame bounds, with the origin added back: the source's coordinates.
    bounds: Option<Bounds>,
    origin: [f64; 3],
    source_up: &'static str,
    materials: Vec<MaterialReport>,
    topology: Topology,
    per_object: Vec<ObjectReport>,
}

#[derive(Serialize)]
struct Bounds {
    min: [f64; 3],
    max: [f64; 3],
    size: [f64; 3],
}

#[derive(Serialize)]
struct MaterialReport {
    name: String,
    base_color: [f32; 4],
    texture: Option<String>,
    texture_found: bool,
}

#[derive(Serialize, Default)]
struct Topology {
    boundary_edges: usize,
    non_manifold_edges: usize,
    degenerate_triangles: usize,
    duplicate_triangles: usize,
    duplicate_vertices: usize,
    unreferenced_vertices: usize,
}

#[derive(Serialize)]
struct ObjectReport {
    name: String,
    triangles: usize,
    vertices: usize,
    boundary_edges: usize,
    non_manifold_edges: usize,
}

pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let mut failed = 0;
    for file in &args.files {
        // One file that cannot be read does not keep the others from being described.
        let loaded = match args.load.load(file) {
            Ok(loaded) => loaded,
            Err(error) if args.files.len() > 1 => {
                out.flush()?;
                eprintln!("error: {}", crate::one_line(&error));
                failed += 1;
                continue;
            }
            Err(error) => return Err(error),
        };
        let report = report(file.display().to_string(), &loaded.scene);
        if args.json {
            serde_json::to_writer_pretty(&mut out, &report)?;
            writeln!(out)?;
        } else {
            print_text(&mut out, &report, args.all)?;
        }
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} files could not be read", args.files.len());
    }
    Ok(())
}

fn report(file: String, scene: &Scene) -> Report {
    let mut topology = Topology::default();
    let per_object = scene
        .objects
        .iter()
        .map(|object| {
            let stats = topology_stats(&object.mesh);
            add(&mut topology, &stats);
            ObjectReport {
                name: object.name.clone(),
                triangles: object.mesh.triangle_count(),
                vertices: object.mesh.vertex_count(),
                boundary_edges: stats.boundary_edges,
                non_manifold_edges: stats.non_manifold_edges,
            }
        })
        .collect();
    let aabb = scene.aabb();
    let origin = scene.origin.to_array();
    let bounds = (!aabb.is_empty()).then(|| Bounds {
        min: add_origin(aabb.min.to_array(), origin),
        max: add_origin(aabb.max.to_array(), origin),
        size: aabb.size().to_array().map(f64::from),
    });
    Report {
        file,
        objects: scene.objects.len(),
        triangles: scene.triangle_count(),
        vertices: scene.vertex_count(),
        bounds,
        origin,
        source_up: match scene.source_up {
            meshwalk_mesh::UpAxis::Y => "y",
            meshwalk_mesh::UpAxis::Z => "z",
        },
        materials: scene.materials.iter().map(material_report).collect(),
        topology,
        per_object,
    }
}

fn add(total: &mut Topology, stats: &TopologyStats) {
    total.boundary_edges += stats.boundary_edges;
    total.non_manifold_edges += stats.non_manifold_edges;
    total.degenerate_triangles += stats.degenerate_triangles;
    total.duplicate_triangles += stats.duplicate_triangles;
    total.duplicate_vertices += stats.duplicate_vertices;
    total.unreferenced_vertices += stats.unreferenced_vertices;
}

fn add_origin(point: [f32; 3], origin: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| f64::from(point[i]) + origin[i])
}

fn material_report(material: &meshwalk_mesh::Material) -> MaterialReport {
    MaterialReport {
        name: material.name.clone(),
        base_color: material.base_color,
        texture: material.texture.as_ref().map(|t| t.uri.clone()),
        texture_found: material
            .texture
            .as_ref()
            .is_some_and(|t| t.source != TextureSource::Missing),
    }
}

const LISTED_OBJECTS: usize = 20;

fn print_text(out: &mut impl Write, report: &Report, all: bool) -> std::io::Result<()> {
    writeln!(out, "{}", report.file)?;
    writeln!(out, "  objects     {}", report.objects)?;
    writeln!(out, "  triangles   {}", report.triangles)?;
    writeln!(out, "  vertices    {}", report.vertices)?;
    if let Some(b) = &report.bounds {
        writeln!(
            out,
            "  bounds      min {}  max {}",
            triple(b.min),
            triple(b.max)
        )?;
        writeln!(out, "  size        {}", triple(b.size))?;
    }
    if report.origin != [0.0; 3] {
        writeln!(
            out,
            "  origin      {} (coordinates are stored relative to it)",
            triple(report.origin)
        )?;
    }
    writeln!(
        out,
        "  up axis     {} in the source (stored Y-up)",
        report.source_up
    )?;
    let t = &report.topology;
    writeln!(
        out,
        "  topology    {} boundary edges, {} non-manifold edges, {} degenerate triangles, \
         {} duplicate triangles, {} duplicate vertices, {} unreferenced vertices",
        t.boundary_edges,
        t.non_manifold_edges,
        t.degenerate_triangles,
        t.duplicate_triangles,
        t.duplicate_vertices,
        t.unreferenced_vertices
    )?;
    writeln!(out, "  materials   {}", report.materials.len())?;
    for m in &report.materials {
        // Names and paths come from the file: printed, they may not steer the terminal.
        let texture = match (m.texture.as_deref().map(printable), m.texture_found) {
            (Some(uri), true) => format!("  texture {uri}"),
            (Some(uri), false) => format!("  texture {uri} (missing)"),
            (None, _) => String::new(),
        };
        let [r, g, b, a] = m.base_color;
        writeln!(
            out,
            "    {}  colour ({r:.3}, {g:.3}, {b:.3}, {a:.3}){texture}",
            printable(&m.name)
        )?;
    }
    if report.objects > 1 {
        writeln!(out, "  {:>10} {:>10}  object", "triangles", "vertices")?;
        let shown = if all { report.objects } else { LISTED_OBJECTS };
        for o in report.per_object.iter().take(shown) {
            let name = printable(&o.name);
            writeln!(out, "  {:>10} {:>10}  {name}", o.triangles, o.vertices)?;
        }
        if report.objects > shown {
            writeln!(
                out,
                "  … {} more (--all lists them)",
                report.objects - shown
            )?;
        }
    }
    Ok(())
}

fn triple(v: [f64; 3]) -> String {
    format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2])
}
