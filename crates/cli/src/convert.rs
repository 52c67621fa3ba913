use std::path::PathBuf;

use clap::Args;

use crate::load_args::LoadArgs;

/// `meshwalk convert IN OUT`.
#[derive(Args, Debug)]
pub struct ConvertArgs {
    /// The model to read (.obj, .3ds, .gltf, .glb, .ply).
    pub input: PathBuf,
    /// Where to write it: .glb (textures embedded) or .obj (with an .mtl beside it).
    pub output: PathBuf,
    /// Replace OUT (and its .mtl) if they exist.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

pub fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    let loaded = args.load.load(&args.input)?;
    let written = meshwalk_io::save(&loaded.scene, &args.output, args.force)?;
    let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    eprintln!(
        "wrote {} ({} objects, {} triangles)",
        files.join(", "),
        loaded.scene.objects.len(),
        loaded.scene.triangle_count()
    );
    Ok(())
}
