//! The contours [`super::build_path`] builds: a rounded square's area and a tangent fillet at a
//! reflex corner between a circle and a line; and the paths it rejects: an unrounded corner, a
//! fillet larger than its edges, an arc whose end is off its circle.

use super::*;

fn square(fillet: f64) -> PathSpec {
    PathSpec {
        start: Vec2::new(0.0, 0.0),
        edges: vec![
            (
                Edge::Line {
                    to: Vec2::new(1.0, 0.0),
                },
                None,
            ),
            (
                Edge::Line {
                    to: Vec2::new(1.0, 1.0),
                },
                None,
            ),
            (
                Edge::Line {
                    to: Vec2::new(0.0, 1.0),
                },
                None,
            ),
        ],
        fillet: Some(fillet),
        closure: Closure::Closed,
    }
}

#[test]
fn rounded_square_has_the_area_of_a_square_minus_its_corners() {
    let r = 0.2;
    let contour = build_path(1, &square(r)).unwrap();
    assert_eq!(contour.pieces.len(), 8);
    let expected = 1.0 - (4.0 - std::f64::consts::PI) * r * r;
    assert!((contour.signed_area() - expected).abs() < 1e-6);
}

#[test]
fn unrounded_corner_is_rejected_with_its_position() {
    let mut spec = square(0.1);
    spec.fillet = None;
    let err = build_path(3, &spec).unwrap_err();
    assert!(matches!(err, GeometryError::SharpCorner { contour: 3, at, .. } if at == [1.0, 0.0]));
}

#[test]
fn fillet_larger_than_the_edges_is_rejected() {
    assert!(matches!(
        build_path(1, &square(0.6)),
        Err(GeometryError::FilletDoesNotFit { .. })
    ));
}

#[test]
fn reflex_corner_between_circle_and_line_gets_a_tangent_fillet() {
    // The upper neck of a dumbbell: line y = 0.3 leaving a unit-half circle at (0.1, 0.3).
    let spec = PathSpec {
        start: Vec2::new(0.1, -0.3),
        edges: vec![
            (
                Edge::Arc {
                    to: Vec2::new(0.1, 0.3),
                    center: Vec2::new(0.5, 0.0),
                    ccw: true,
                },
                Some(0.05),
            ),
            (
                Edge::Line {
                    to: Vec2::new(-0.1, 0.3),
                },
                None,
            ),
            (
                Edge::Arc {
                    to: Vec2::new(-0.1, -0.3),
                    center: Vec2::new(-0.5, 0.0),
                    ccw: true,
                },
                Some(0.05),
            ),
        ],
        fillet: Some(0.05),
        closure: Closure::Closed,
    };
    let contour = build_path(1, &spec).unwrap();
    // Each fillet centre sits 0.55 from its lobe centre and 0.35 from the axis.
    let fillet_centres: Vec<Vec2> = contour
        .pieces
        .iter()
        .filter_map(|p| match *p {
            Piece::Arc { center, radius, .. } if (radius - 0.05).abs() < 1e-12 => Some(center),
            _ => None,
        })
        .collect();
    assert_eq!(fillet_centres.len(), 4);
    for c in fillet_centres {
        let lobe = Vec2::new(0.5 * c.x.signum(), 0.0);
        assert!(((c - lobe).norm() - 0.55).abs() < 1e-12);
        assert!((c.y.abs() - 0.35).abs() < 1e-12);
    }
    assert!(contour.signed_area() > 0.0);
}

#[test]
fn arc_whose_end_is_off_its_circle_is_rejected() {
    let spec = PathSpec {
        start: Vec2::new(1.0, 0.0),
        edges: vec![(
            Edge::Arc {
                to: Vec2::new(0.0, 1.1),
                center: Vec2::zeros(),
                ccw: true,
            },
            None,
        )],
        fillet: Some(0.1),
        closure: Closure::Closed,
    };
    assert!(matches!(
        build_path(1, &spec),
        Err(GeometryError::ArcRadiusMismatch { .. })
    ));
}
