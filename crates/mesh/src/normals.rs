use meshwalk_geom::Vec3;

/// Smooth vertex normals: the sum of the incident faces' unnormalised normals, so each
/// face counts by its area (a sliver does not tilt its neighbours), then normalised.
/// A vertex that no face with area touches gets +Y, so every normal is a unit vector.
#[must_use]
pub fn vertex_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let face = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        sums[a] += face;
        sums[b] += face;
        sums[c] += face;
    }
    sums.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_counter_clockwise_triangle_in_xz_faces_down() {
        // Seen from +Y, (0,0,0) → (1,0,0) → (0,0,1) turns clockwise, so it faces −Y.
        let normals = vertex_normals(&[Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::ONE], &[0, 1, 2]);
        assert_eq!(normals[..3], [Vec3::NEG_Y; 3]);
        assert_eq!(normals[3], Vec3::Y, "unreferenced vertex gets the fallback");
    }
}
