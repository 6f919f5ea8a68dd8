//! `[[boundary]]`: circles, polygons and paths turned into the contours of Ω, each value checked
//! and every problem named by its curve and edge.

use super::error::{invalid, SceneError};
use super::file::{BoundarySpec, EndsSpec, RoleSpec, SideSpec};
use super::values::{finite_point, wall_length};
use crate::physics::geometry::{
    self, Closure, Contour, Domain, Edge, GeometryError, PathSpec, Role,
};

fn closed_role(index: usize, role: RoleSpec) -> Result<Role, SceneError> {
    match role {
        RoleSpec::Outer => Ok(Role::Outer),
        RoleSpec::Hole => Ok(Role::Hole),
        RoleSpec::Wall => Err(invalid(
            format!("boundary #{index}.role"),
            "a closed curve is an `outer` boundary or a `hole`; `wall` is for paths with ends = \"infinite\"",
        )),
    }
}

pub(super) fn boundary_curve(
    index: usize,
    spec: &BoundarySpec,
) -> Result<(Contour, Role), SceneError> {
    let field = |name: &str| format!("boundary #{index}.{name}");
    match spec {
        BoundarySpec::Circle {
            center,
            radius,
            role,
        } => {
            let center = finite_point(&field("center"), *center)?;
            let radius = wall_length(&field("radius"), *radius)?;
            Ok((Contour::circle(center, radius), closed_role(index, *role)?))
        }
        BoundarySpec::Polygon {
            vertices,
            fillet,
            role,
        } => {
            if vertices.len() < 3 {
                return Err(invalid(
                    field("vertices"),
                    "a polygon needs at least 3 vertices",
                ));
            }
            let points = vertices
                .iter()
                .map(|v| finite_point(&field("vertices"), *v))
                .collect::<Result<Vec<_>, _>>()?;
            let path = PathSpec {
                start: points[0],
                edges: points[1..]
                    .iter()
                    .map(|&to| (Edge::Line { to }, None))
                    .collect(),
                fillet: Some(wall_length(&field("fillet"), *fillet)?),
                closure: Closure::Closed,
            };
            Ok((
                geometry::build_path(index, &path)?,
                closed_role(index, *role)?,
            ))
        }
        BoundarySpec::Path {
            start,
            edges,
            fillet,
            ends,
            role,
            interior,
        } => {
            let mut path_edges = Vec::with_capacity(edges.len());
            for (k, edge) in edges.iter().enumerate() {
                let edge_field = |name: &str| format!("boundary #{index}.edges[{}].{name}", k + 1);
                let corner = edge
                    .fillet
                    .map(|r| wall_length(&edge_field("fillet"), r))
                    .transpose()?;
                let parsed = match (edge.line_to, edge.arc_to) {
                    (Some(to), None) => {
                        if edge.center.is_some() || edge.ccw.is_some() {
                            return Err(invalid(
                                edge_field("line_to"),
                                "a straight edge takes no `center` or `ccw`",
                            ));
                        }
                        Edge::Line {
                            to: finite_point(&edge_field("line_to"), to)?,
                        }
                    }
                    (None, Some(to)) => {
                        let (Some(center), Some(ccw)) = (edge.center, edge.ccw) else {
                            return Err(invalid(
                                edge_field("arc_to"),
                                "an arc edge needs `center` and `ccw` (true: counter-clockwise)",
                            ));
                        };
                        Edge::Arc {
                            to: finite_point(&edge_field("arc_to"), to)?,
                            center: finite_point(&edge_field("center"), center)?,
                            ccw,
                        }
                    }
                    _ => {
                        return Err(invalid(
                            format!("boundary #{index}.edges[{}]", k + 1),
                            "give exactly one of `line_to` or `arc_to`",
                        ))
                    }
                };
                path_edges.push((parsed, corner));
            }
            let fillet = fillet
                .map(|r| wall_length(&field("fillet"), r))
                .transpose()?;
            // One straight edge and the closing edge back along it enclose nothing; said plainly
            // rather than as the cusp the geometry would find.
            if *ends == EndsSpec::Closed
                && edges.len() < 2
                && edges.iter().all(|e| e.arc_to.is_none())
            {
                return Err(GeometryError::TooFewEdges { contour: index }.into());
            }
            let closure = match ends {
                EndsSpec::Closed => Closure::Closed,
                EndsSpec::Infinite => Closure::InfiniteEnds,
            };
            let role = match (closure, role, interior) {
                (Closure::Closed, role, None) => closed_role(index, *role)?,
                (Closure::InfiniteEnds, RoleSpec::Wall, Some(SideSpec::Left)) => Role::WallLeft,
                (Closure::InfiniteEnds, RoleSpec::Wall, Some(SideSpec::Right)) => Role::WallRight,
                (Closure::InfiniteEnds, _, _) => {
                    return Err(invalid(
                        field("role"),
                        "a path with ends = \"infinite\" is a wall: set role = \"wall\" and interior = \"left\" or \"right\" (the side of Ω when walking along the path)",
                    ))
                }
                (Closure::Closed, _, Some(_)) => {
                    return Err(invalid(
                        field("interior"),
                        "`interior` is only for walls (ends = \"infinite\"); a closed path uses role = \"outer\" or \"hole\"",
                    ))
                }
            };
            let path = PathSpec {
                start: finite_point(&field("start"), *start)?,
                edges: path_edges,
                fillet,
                closure,
            };
            Ok((geometry::build_path(index, &path)?, role))
        }
    }
}

/// Ω from the file's `[[boundary]]` curves.
pub(super) fn domain(specs: &[BoundarySpec]) -> Result<Domain, SceneError> {
    if specs.is_empty() {
        return Err(GeometryError::NoBoundary.into());
    }
    let curves = specs
        .iter()
        .enumerate()
        .map(|(k, spec)| boundary_curve(k + 1, spec))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Domain::new(curves)?)
}
