//! Times the demo campus's generation at the default detail and prints what it made:
//! `cargo bench -p meshwalk-campus`.

use std::time::Instant;

use meshwalk_campus::{generate, CampusOptions};

fn main() {
    let options = CampusOptions::default();
    let mut times = Vec::new();
    let mut campus = generate(&options);
    for _ in 0..5 {
        let start = Instant::now();
        campus = generate(&options);
        times.push(start.elapsed());
    }
    times.sort();
    let scene = &campus.scene;
    let library = scene
        .objects
        .iter()
        .find(|o| o.name == "Library")
        .map_or(0, |o| o.mesh.triangle_count());
    println!(
        "campus: {} objects, {} triangles (Library {library}), {} vertices; generated in {:?} (median of 5, fastest {:?})",
        scene.objects.len(),
        scene.triangle_count(),
        scene.vertex_count(),
        times[2],
        times[0],
    );
}
