//! Which property plays which role: a vertex's value slots and a face's corner list.

use super::header::{Element, Fault, Header, Kind, Scalar};
use crate::Location;

/// What each vertex property is read into: an index into a vertex's slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Role {
    X,
    Y,
    Z,
    Nx,
    Ny,
    Nz,
    U,
    V,
}

pub(super) const SLOTS: usize = 8;

pub(super) type Slots = [f64; SLOTS];

/// Texture coordinate names in the order they are looked for.
const UV_NAMES: [[&str; 2]; 4] = [
    ["u", "v"],
    ["s", "t"],
    ["texture_u", "texture_v"],
    ["texture_s", "texture_t"],
];

pub(super) struct VertexPlan {
    /// The role of each property; `None` is skipped.
    pub(super) roles: Vec<Option<Role>>,
    pub(super) has_normals: bool,
    pub(super) has_uvs: bool,
}

pub(super) struct FacePlan {
    /// Which property holds the polygon's vertex indices.
    pub(super) list: usize,
    pub(super) count: Scalar,
    pub(super) item: Scalar,
}

pub(super) enum Plan {
    Vertex(VertexPlan),
    Face(FacePlan),
    Skip,
}

pub(super) fn plan_elements(header: &Header) -> Result<Vec<Plan>, Fault> {
    let mut seen_vertex = false;
    let mut seen_face = false;
    header
        .elements
        .iter()
        .map(|element| {
            let seen = match element.name.as_str() {
                "vertex" => &mut seen_vertex,
                "face" => &mut seen_face,
                _ => return Ok(Plan::Skip),
            };
            if std::mem::replace(seen, true) {
                return Err(Fault::new(
                    Location::Line(element.line),
                    format!("a second `{}` element", element.name),
                ));
            }
            if element.name == "vertex" {
                plan_vertices(element).map(Plan::Vertex)
            } else {
                plan_faces(element).map(Plan::Face)
            }
        })
        .collect()
}

fn plan_vertices(element: &Element) -> Result<VertexPlan, Fault> {
    if element.count > u64::from(u32::MAX) {
        return Err(Fault::new(
            Location::Line(element.line),
            format!(
                "{} vertices are more than 32-bit indices can address",
                element.count
            ),
        ));
    }
    let mut roles = vec![None; element.properties.len()];
    for (name, role) in [("x", Role::X), ("y", Role::Y), ("z", Role::Z)] {
        let Some((i, property)) = element.find(name) else {
            return Err(Fault::new(
                Location::Line(element.line),
                format!("element vertex has no `{name}` property"),
            ));
        };
        if !matches!(property.kind, Kind::Scalar(_)) {
            return Err(Fault::new(
                Location::Line(property.line),
                format!("vertex property `{name}` is a list, not a number"),
            ));
        }
        assign(&mut roles, i, role);
    }
    let scalar = |name: &str| {
        element
            .find(name)
            .filter(|(_, p)| matches!(p.kind, Kind::Scalar(_)))
            .map(|(i, _)| i)
    };
    let normals = [scalar("nx"), scalar("ny"), scalar("nz")];
    let has_normals = normals.iter().all(Option::is_some);
    if has_normals {
        for (i, role) in normals.into_iter().zip([Role::Nx, Role::Ny, Role::Nz]) {
            assign(&mut roles, i.unwrap_or_default(), role);
        }
    }
    let uvs = UV_NAMES
        .iter()
        .find_map(|[u, v]| Some((scalar(u)?, scalar(v)?)));
    if let Some((u, v)) = uvs {
        assign(&mut roles, u, Role::U);
        assign(&mut roles, v, Role::V);
    }
    Ok(VertexPlan {
        roles,
        has_normals,
        has_uvs: uvs.is_some(),
    })
}

fn assign(roles: &mut [Option<Role>], property: usize, role: Role) {
    if let Some(slot) = roles.get_mut(property) {
        *slot = Some(role);
    }
}

fn plan_faces(element: &Element) -> Result<FacePlan, Fault> {
    let found = element
        .find("vertex_indices")
        .or_else(|| element.find("vertex_index"));
    let Some((list, property)) = found else {
        return Err(Fault::new(
            Location::Line(element.line),
            "element face has no `vertex_indices` list",
        ));
    };
    match property.kind {
        Kind::List { count, item } if item.is_integer() => Ok(FacePlan { list, count, item }),
        _ => Err(Fault::new(
            Location::Line(property.line),
            format!("`{}` must be a list of integers", property.name),
        )),
    }
}
