//! Property tests of the object octree: culling against brute force, linked against
//! linear, under random edits, and the linear blob round trip.

mod common;

use common::Rng;
use meshwalk_geom::{
    look_at_rh, perspective_rh_gl, Aabb, Containment, DepthRange, Frustum, Mat4, Vec3, Vec4,
};
use meshwalk_spatial::{BlobError, LinearOctree, Octree, OctreeOptions};

fn random_camera(rng: &mut Rng, size: f32) -> (Frustum, Mat4) {
    let eye = rng.vec3(
        Vec3::new(-0.1 * size, 1.0, -0.1 * size),
        Vec3::new(1.1 * size, 60.0, 1.1 * size),
    );
    let yaw = rng.range(0.0, std::f32::consts::TAU);
    let pitch = rng.range(-0.6, 0.3);
    let dir = Vec3::new(
        yaw.cos() * pitch.cos(),
        pitch.sin(),
        yaw.sin() * pitch.cos(),
    );
    let far = rng.range(20.0, 2.0 * size);
    let vp = perspective_rh_gl(rng.range(0.5, 1.5), rng.range(0.5, 2.2), 0.1, far)
        * look_at_rh(eye, eye + dir, Vec3::Y);
    (
        Frustum::from_view_projection(vp, DepthRange::NegativeOneToOne).unwrap(),
        vp,
    )
}

fn brute_force(frustum: &Frustum, objects: impl Iterator<Item = (u32, Aabb)>) -> Vec<u32> {
    objects
        .filter(|(_, b)| frustum.classify_aabb(b) != Containment::Outside)
        .map(|(id, _)| id)
        .collect()
}

fn sorted(mut v: Vec<u32>) -> Vec<u32> {
    v.sort_unstable();
    v
}

#[test]
fn culling_equals_brute_force_and_never_drops_a_visible_object() {
    for seed in 0..20u64 {
        let mut rng = Rng::new(seed);
        let size = 1000.0;
        let count = 500 + rng.below(3000);
        let boxes = common::city_boxes(&mut rng, count, size);
        let options = OctreeOptions {
            max_depth: 1 + rng.below(10) as u32,
            max_items_per_node: 1 + rng.below(24),
        };
        let tree = Octree::build(&boxes, options).unwrap();
        let linear = LinearOctree::from_octree(&tree);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..30 {
            let (frustum, vp) = random_camera(&mut rng, size);
            linear.cull(&frustum, &mut a);
            tree.cull(&frustum, &mut b);
            let expected = brute_force(&frustum, tree.objects());
            let a = sorted(a.clone());
            assert_eq!(
                a,
                sorted(b.clone()),
                "seed {seed}: linked and linear differ"
            );
            assert_eq!(a, expected, "seed {seed}: culling differs from brute force");
            // Points really inside the frustum (unprojected from NDC): any object box
            // containing one must be reported.
            let inverse = vp.inverse();
            for _ in 0..60 {
                let ndc = Vec4::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    1.0,
                );
                let p = inverse * ndc;
                let p = p.truncate() / p.w;
                for (id, b) in boxes.iter().enumerate() {
                    if b.contains_point(p) {
                        assert!(
                            a.binary_search(&(id as u32)).is_ok(),
                            "seed {seed}: dropped {id}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn linked_and_linear_agree_after_random_edits() {
    let mut rng = Rng::new(77);
    let size = 500.0;
    let boxes = common::city_boxes(&mut rng, 2000, size);
    let mut tree = Octree::build(&boxes, OctreeOptions::default()).unwrap();
    let mut live: Vec<u32> = (0..boxes.len() as u32).collect();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for round in 0..40 {
        for _ in 0..200 {
            match rng.below(3) {
                0 if !live.is_empty() => {
                    let k = rng.below(live.len());
                    let id = live.swap_remove(k);
                    assert!(tree.remove(id).is_some());
                }
                1 if !live.is_empty() => {
                    let id = live[rng.below(live.len())];
                    // Moves include leaving the root cube.
                    let b = common::city_boxes(&mut rng, 1, size * 1.4)[0];
                    tree.update(
                        id,
                        Aabb::new(
                            b.min - Vec3::splat(0.2 * size),
                            b.max - Vec3::splat(0.2 * size),
                        ),
                    )
                    .unwrap();
                }
                _ => {
                    let b = common::city_boxes(&mut rng, 1, size)[0];
                    live.push(tree.insert(b).unwrap());
                }
            }
        }
        assert_eq!(tree.len(), live.len());
        let linear = LinearOctree::from_octree(&tree);
        assert_eq!(linear.len(), live.len());
        for _ in 0..10 {
            let (frustum, _) = random_camera(&mut rng, size);
            linear.cull(&frustum, &mut a);
            tree.cull(&frustum, &mut b);
            let a = sorted(a.clone());
            assert_eq!(a, sorted(b.clone()), "round {round}");
            assert_eq!(a, brute_force(&frustum, tree.objects()), "round {round}");
        }
    }
}

#[test]
fn everything_visible_from_afar_and_nothing_from_behind() {
    let mut rng = Rng::new(5);
    let boxes = common::city_boxes(&mut rng, 1000, 100.0);
    let linear =
        LinearOctree::from_octree(&Octree::build(&boxes, OctreeOptions::default()).unwrap());
    let eye = Vec3::new(50.0, 2000.0, 50.0);
    let vp = perspective_rh_gl(1.0, 1.0, 1.0, 5000.0)
        * look_at_rh(eye, Vec3::new(50.0, 0.0, 50.0), Vec3::Z);
    let f = Frustum::from_view_projection(vp, DepthRange::NegativeOneToOne).unwrap();
    let mut out = Vec::new();
    linear.cull(&f, &mut out);
    assert_eq!(out.len(), 1000);
    let vp = perspective_rh_gl(1.0, 1.0, 1.0, 5000.0) * look_at_rh(eye, eye + Vec3::Y, Vec3::Z);
    let f = Frustum::from_view_projection(vp, DepthRange::NegativeOneToOne).unwrap();
    linear.cull(&f, &mut out);
    assert!(out.is_empty());
}

#[test]
fn linear_blob_round_trips() {
    let mut rng = Rng::new(11);
    for count in [0usize, 1, 17, 3000] {
        let boxes = common::city_boxes(&mut rng, count, 300.0);
        let linear =
            LinearOctree::from_octree(&Octree::build(&boxes, OctreeOptions::default()).unwrap());
        let bytes = linear.to_bytes();
        assert_eq!(LinearOctree::from_bytes(&bytes).unwrap(), linear);
    }
}

#[test]
fn corrupted_linear_blobs_are_rejected_without_panic() {
    let mut rng = Rng::new(12);
    let boxes = common::city_boxes(&mut rng, 400, 300.0);
    let linear = LinearOctree::from_octree(
        &Octree::build(
            &boxes,
            OctreeOptions {
                max_depth: 6,
                max_items_per_node: 4,
            },
        )
        .unwrap(),
    );
    let bytes = linear.to_bytes();
    assert!(matches!(
        LinearOctree::from_bytes(b"MWCI\x01\0\0\0"),
        Err(BlobError::BadMagic { .. })
    ));
    let mut v2 = bytes.clone();
    v2[4] = 2;
    assert!(matches!(
        LinearOctree::from_bytes(&v2),
        Err(BlobError::UnsupportedVersion { found: 2, .. })
    ));
    for cut in [0, 3, 7, 11, 15, bytes.len() / 2, bytes.len() - 1] {
        assert!(
            LinearOctree::from_bytes(&bytes[..cut]).is_err(),
            "truncated at {cut}"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        LinearOctree::from_bytes(&longer),
        Err(BlobError::TrailingBytes { extra: 1 })
    );
    let mut huge = bytes.clone();
    huge[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(LinearOctree::from_bytes(&huge).is_err());
    // Random byte flips in the node records: rejected, or accepted and still safe to cull.
    let (frustum, _) = random_camera(&mut rng, 300.0);
    let mut out = Vec::new();
    let mut rejected = 0;
    for _ in 0..3000 {
        let mut b = bytes.clone();
        for _ in 0..1 + rng.below(4) {
            let at = 16 + rng.below(b.len() - 16);
            b[at] ^= 1 << rng.below(8);
        }
        match LinearOctree::from_bytes(&b) {
            Ok(t) => t.cull(&frustum, &mut out),
            Err(_) => rejected += 1,
        }
    }
    assert!(rejected > 100, "{rejected}");
}
