//! Walls in space: every kind of surface of revolution, extrusions and obstacles, checked as
//! properties on random points (including points on and next to an axis of revolution), against
//! closed forms, and through the errors that name what is wrong.

use crate::common::persisted_failures;
use confine::physics::geometry::{
    build_path, BoundaryQuery, Closure, Contour, Domain, Domain3, Edge, GeometryError, PathSpec,
    Role, Solid, Sweep,
};
use confine::physics::{Vec2, Vec3};
use confine::scene::{catalog, Overrides};
use proptest::prelude::*;

fn path(start: [f64; 2], edges: Vec<Edge>, fillet: Option<f64>, closure: Closure) -> Contour {
    let spec = PathSpec {
        start: Vec2::new(start[0], start[1]),
        edges: edges.into_iter().map(|e| (e, None)).collect(),
        fillet,
        closure,
    };
    build_path(1, &spec).unwrap()
}

fn line(x: f64, y: f64) -> Edge {
    Edge::Line {
        to: Vec2::new(x, y),
    }
}

fn polygon(vertices: &[[f64; 2]], fillet: f64) -> Contour {
    let edges = vertices[1..].iter().map(|v| line(v[0], v[1])).collect();
    path(vertices[0], edges, Some(fillet), Closure::Closed)
}

fn domain(curves: Vec<(Contour, Role)>) -> Domain {
    Domain::new(curves).unwrap()
}

fn revolved(section: Domain) -> Solid {
    Solid::new(1, section, Sweep::about_x_axis()).unwrap()
}

fn single(solid: Solid) -> Domain3 {
    Domain3::new(solid, Vec::new()).unwrap()
}

fn scene_domain(name: &str) -> Domain {
    catalog::load(name)
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap()
        .setup
        .domain
}

fn circle(x: f64, y: f64, radius: f64) -> Contour {
    Contour::circle(Vec2::new(x, y), radius)
}

/// Walls at v = ±half_height with a ring-shaped bump of depth `bump` at u = 0 (none for 0).
fn pipe_section(half_height: f64, bump: f64) -> Vec<(Contour, Role)> {
    let wall = |sign: f64| {
        let y = sign * half_height;
        let edges = if bump == 0.0 {
            vec![line(3.0, y)]
        } else {
            vec![
                line(-0.5, y),
                line(0.0, sign * (half_height - bump)),
                line(0.5, y),
                line(3.0, y),
            ]
        };
        path([-3.0, y], edges, Some(0.1), Closure::InfiniteEnds)
    };
    vec![(wall(-1.0), Role::WallLeft), (wall(1.0), Role::WallRight)]
}

/// A cup of revolution: its section is a bracket open towards +u, symmetric about the axis.
fn cup() -> Contour {
    polygon(
        &[
            [0.0, -0.4],
            [0.5, -0.4],
            [0.5, -0.3],
            [0.1, -0.3],
            [0.1, 0.3],
            [0.5, 0.3],
            [0.5, 0.4],
            [0.0, 0.4],
        ],
        0.04,
    )
}

/// Every kind of wall of space, with a name for messages, built once: each obstacle's clearance
/// check samples its whole surface.
fn domains() -> &'static [(&'static str, Domain3)] {
    static DOMAINS: std::sync::LazyLock<Vec<(&'static str, Domain3)>> =
        std::sync::LazyLock::new(build_domains);
    &DOMAINS
}

fn build_domains() -> Vec<(&'static str, Domain3)> {
    let capsule = path(
        [-1.0, -0.5],
        vec![
            line(1.0, -0.5),
            Edge::Arc {
                to: Vec2::new(1.0, 0.5),
                center: Vec2::new(1.0, 0.0),
                ccw: true,
            },
            line(-1.0, 0.5),
            Edge::Arc {
                to: Vec2::new(-1.0, -0.5),
                center: Vec2::new(-1.0, 0.0),
                ccw: true,
            },
        ],
        None,
        Closure::Closed,
    );
    let hourglass = polygon(
        &[
            [-1.0, -0.8],
            [0.0, -0.25],
            [1.0, -0.8],
            [1.0, 0.8],
            [0.0, 0.25],
            [-1.0, 0.8],
        ],
        0.1,
    );
    let square = polygon(&[[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]], 0.2);
    let mut pipe_with_cup = pipe_section(0.6, 0.0);
    pipe_with_cup.push((cup(), Role::Hole));
    let ball_obstacle = |x: f64, y: f64, z: f64, radius: f64| {
        Solid::new(
            2,
            domain(vec![(circle(0.0, 0.0, radius), Role::Outer)]),
            Sweep::Revolution {
                origin: Vec3::new(x, y, z),
                axis: Vec3::x(),
            },
        )
        .unwrap()
    };
    let tilted_axis = Vec3::new(1.0, 2.0, -0.5).normalize();
    vec![
        (
            "ball",
            single(revolved(domain(vec![(circle(0.0, 0.0, 1.0), Role::Outer)]))),
        ),
        (
            "capsule",
            single(revolved(domain(vec![(capsule, Role::Outer)]))),
        ),
        (
            "rounded cylinder",
            single(revolved(domain(vec![(
                polygon(&[[-1.0, -0.6], [1.0, -0.6], [1.0, 0.6], [-1.0, 0.6]], 0.2),
                Role::Outer,
            )]))),
        ),
        (
            "dumbbell of revolution",
            single(revolved(scene_domain("dumbbell"))),
        ),
        (
            "torus",
            single(revolved(domain(vec![(circle(0.0, 1.0, 0.4), Role::Outer)]))),
        ),
        (
            "hourglass pore",
            single(revolved(domain(vec![(hourglass, Role::Outer)]))),
        ),
        ("pipe", single(revolved(domain(pipe_section(0.6, 0.0))))),
        (
            "pipe with a ring bump",
            single(revolved(domain(pipe_section(0.6, 0.25)))),
        ),
        ("pipe with a cup", single(revolved(domain(pipe_with_cup)))),
        (
            "ball about a tilted axis",
            single(
                Solid::new(
                    1,
                    domain(vec![(circle(0.2, 0.0, 0.7), Role::Outer)]),
                    Sweep::Revolution {
                        origin: Vec3::new(0.1, -0.2, 0.3),
                        axis: tilted_axis,
                    },
                )
                .unwrap(),
            ),
        ),
        (
            "square duct",
            single(
                Solid::new(
                    1,
                    domain(vec![(square.clone(), Role::Outer)]),
                    Sweep::Extrusion,
                )
                .unwrap(),
            ),
        ),
        (
            "horseshoe duct",
            single(Solid::new(1, scene_domain("horseshoe"), Sweep::Extrusion).unwrap()),
        ),
        (
            "dumbbell duct",
            single(Solid::new(1, scene_domain("dumbbell"), Sweep::Extrusion).unwrap()),
        ),
        (
            "square duct with a ball",
            Domain3::new(
                Solid::new(1, domain(vec![(square, Role::Outer)]), Sweep::Extrusion).unwrap(),
                vec![ball_obstacle(0.2, -0.1, 0.0, 0.4)],
            )
            .unwrap(),
        ),
        (
            "pipe with a ball off its axis and a ring",
            Domain3::new(
                revolved(domain(pipe_section(0.6, 0.0))),
                vec![
                    ball_obstacle(0.5, 0.2, 0.1, 0.2),
                    revolved(domain(vec![(circle(-1.0, 0.4, 0.1), Role::Outer)])),
                ],
            )
            .unwrap(),
        ),
    ]
}

/// Where to sample: the walls' finite part, widened.
fn sampling_box(domain: &Domain3) -> (Vec3, Vec3) {
    let (lo, hi) = domain.finite_bounding_box();
    (lo - Vec3::repeat(0.3), hi + Vec3::repeat(0.3))
}

fn point_in(domain: &Domain3, u: [f64; 3]) -> Vec3 {
    let (lo, hi) = sampling_box(domain);
    Vec3::new(
        lo.x + u[0] * (hi.x - lo.x),
        lo.y + u[1] * (hi.y - lo.y),
        lo.z + u[2] * (hi.z - lo.z),
    )
}

/// A point on or within `10^-exponent` of the axis of a revolution about x₁ (for revolutions about
/// other axes, a point of the box).
fn near_the_axis(domain: &Domain3, along: f64, exponent: f64, angle: f64) -> Vec3 {
    let (lo, hi) = sampling_box(domain);
    let x = lo.x + along * (hi.x - lo.x);
    let offset = if exponent > 300.0 {
        0.0
    } else {
        10f64.powf(-exponent)
    };
    Vec3::new(x, offset * angle.cos(), offset * angle.sin())
}

fn check_point(name: &str, domain: &Domain3, p: Vec3) -> Result<(), TestCaseError> {
    let b = domain.nearest(p);
    prop_assert!(
        (b.normal.norm() - 1.0).abs() < 1e-14,
        "{name}: normal {:?}",
        b.normal
    );
    prop_assert!(
        (p - b.point - b.signed_distance * b.normal).norm() < 1e-12,
        "{name}: p {p:?}, foot {:?}, sd {}",
        b.point,
        b.signed_distance
    );
    prop_assert!(
        domain.signed_distance(b.point).abs() < 1e-12,
        "{name}: the foot {:?} of {p:?} is {} off the wall",
        b.point,
        domain.signed_distance(b.point)
    );
    let q = domain.project(p);
    if b.signed_distance > 0.0 {
        prop_assert!(domain.signed_distance(q).abs() < 1e-12);
    } else {
        prop_assert_eq!(q, p);
    }
    prop_assert!(
        (domain.project(q) - q).norm() < 1e-15,
        "{name}: projection of {q:?} moves"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: persisted_failures("geometry-space-nearest-point.txt"),
        ..ProptestConfig::with_cases(600)
    })]

    #[test]
    fn every_wall_of_space_has_a_unit_normal_an_exact_foot_and_an_idempotent_projection(
        index in 0..15usize, u in prop::array::uniform3(0.0..1.0f64)
    ) {
        let (name, domain) = &domains()[index];
        check_point(name, domain, point_in(domain, u))?;
    }

    #[test]
    fn points_on_and_next_to_the_axis_are_answered_alike(
        index in 0..10usize, along in 0.0..1.0f64, exponent in prop_oneof![Just(400.0), 0.5..310.0f64],
        angle in 0.0..std::f64::consts::TAU
    ) {
        let (name, domain) = &domains()[index];
        check_point(name, domain, near_the_axis(domain, along, exponent, angle))?;
    }

    #[test]
    fn points_along_the_normal_find_their_foot_to_round_off(
        index in 0..15usize, u in prop::array::uniform3(0.0..1.0f64), offset in -0.02..0.02f64
    ) {
        let (name, domain) = &domains()[index];
        // A wall point: the foot of a random point of the box.
        let foot = domain.nearest(point_in(domain, u));
        // Within the smallest radius of curvature (0.04 here) the foot is the unique nearest point.
        let p = foot.point + offset * foot.normal;
        let b = domain.nearest(p);
        prop_assert!((b.point - foot.point).norm() < 1e-12, "{name}: {:?} vs {:?}", b.point, foot.point);
        prop_assert!((b.signed_distance - offset).abs() < 1e-12);
    }

    #[test]
    fn the_signed_distance_is_one_lipschitz(
        index in 0..15usize, u in prop::array::uniform3(0.0..1.0f64),
        direction in prop::array::uniform3(-1.0..1.0f64), log_length in -6.0..0.5f64
    ) {
        let (name, domain) = &domains()[index];
        let p = point_in(domain, u);
        let d = Vec3::from(direction);
        prop_assume!(d.norm() > 1e-3);
        let q = p + 10f64.powf(log_length) * d.normalize();
        let (dp, dq) = (domain.signed_distance(p), domain.signed_distance(q));
        prop_assert!((dp - dq).abs() <= (p - q).norm() * (1.0 + 1e-12) + 1e-15,
            "{name}: |sd(p) − sd(q)| = {} > |p − q| = {}", (dp - dq).abs(), (p - q).norm());
    }

    #[test]
    fn the_normal_is_orthogonal_to_the_surface(
        index in 0..15usize, u in prop::array::uniform3(0.0..1.0f64), turn in 0.0..std::f64::consts::TAU
    ) {
        let (name, domain) = &domains()[index];
        let b = domain.nearest(point_in(domain, u));
        // A tangent direction at the foot: the normal's orthogonal complement, turned by `turn`.
        let helper = if b.normal.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
        let t1 = (helper - helper.dot(&b.normal) * b.normal).normalize();
        let tangent = turn.cos() * t1 + turn.sin() * b.normal.cross(&t1);
        let h = 1e-6;
        let ahead = domain.nearest(b.point + h * tangent).point;
        let behind = domain.nearest(b.point - h * tangent).point;
        let chord = ahead - behind;
        // The chord is tangent to the wall up to O(κh), κ ≤ 25 (the 0.04 fillets).
        prop_assert!(chord.norm() > 1.9 * h, "{name}: chord {chord:?}");
        prop_assert!(chord.normalize().dot(&b.normal).abs() < 1e-4,
            "{name}: at {:?}, chord {chord:?}, normal {:?}", b.point, b.normal);
    }
}

#[test]
fn closed_forms_of_the_ball_torus_capsule_and_pipe() {
    let all = domains();
    let find = |name: &str| &all.iter().find(|(n, _)| *n == name).unwrap().1;
    let points = [
        Vec3::new(0.3, -0.2, 0.7),
        Vec3::new(-1.4, 0.9, 0.2),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.8, 0.0, 0.0),
        Vec3::new(2.5, -0.1, 1e-9),
        Vec3::new(-0.1, 1e-200, -1e-210),
    ];
    for p in points {
        let rho = (p.y * p.y + p.z * p.z).sqrt();
        let ball = find("ball").signed_distance(p);
        assert!(
            (ball - (p.norm() - 1.0)).abs() < 1e-15,
            "ball at {p:?}: {ball}"
        );
        let torus = find("torus").signed_distance(p);
        let exact = (p.x * p.x + (rho - 1.0).powi(2)).sqrt() - 0.4;
        assert!(
            (torus - exact).abs() < 1e-15,
            "torus at {p:?}: {torus} vs {exact}"
        );
        let capsule = find("capsule").signed_distance(p);
        let exact = Vec2::new(p.x - p.x.clamp(-1.0, 1.0), rho).norm() - 0.5;
        assert!(
            (capsule - exact).abs() < 1e-15,
            "capsule at {p:?}: {capsule} vs {exact}"
        );
        let pipe = find("pipe").signed_distance(p);
        assert!((pipe - (rho - 0.6)).abs() < 1e-15, "pipe at {p:?}: {pipe}");
        let square = find("square duct").nearest(p + Vec3::new(0.0, 0.0, 1e5));
        assert!((square.point.z - (p.z + 1e5)).abs() < 1e-9 && square.normal.z == 0.0);
    }
    // On the axis of the ball every direction is as near: the answer is still a unit normal
    // with the centre one radius inside.
    let centre = find("ball").nearest(Vec3::zeros());
    assert!((centre.signed_distance + 1.0).abs() < 1e-15);
    assert!((centre.point.norm() - 1.0).abs() < 1e-15);
    // A pole: the normal along the axis.
    let pole = find("ball").nearest(Vec3::new(0.5, 0.0, 0.0));
    assert!((pole.point - Vec3::x()).norm() < 1e-15 && (pole.normal - Vec3::x()).norm() < 1e-15);
}

#[test]
fn curvature_radii_are_the_meridians_and_the_parallels() {
    let all = domains();
    let radius = |name: &str| {
        all.iter()
            .find(|(n, _)| *n == name)
            .unwrap()
            .1
            .min_curvature_radius()
            .unwrap()
    };
    // The ball: 1 both ways. The torus: its tube (0.4), not its inner equator (1 − 0.4 = 0.6).
    assert!((radius("ball") - 1.0).abs() < 1e-6, "{}", radius("ball"));
    assert!((radius("torus") - 0.4).abs() < 1e-6, "{}", radius("torus"));
    assert!((radius("capsule") - 0.5).abs() < 1e-6);
    assert!((radius("pipe") - 0.6).abs() < 1e-6);
    // The square duct is as curved as its fillets, the ball in it as its radius.
    assert!((radius("square duct with a ball") - 0.2).abs() < 1e-9);
    let thin = single(revolved(domain(vec![(
        circle(0.0, 0.35, 0.3),
        Role::Outer,
    )])));
    // A torus with an inner equator of radius 0.05: the parallel there curves it most. The
    // parallels are measured at the section's polyline points (chords of 1e-5), which miss the
    // equator by up to 0.008 rad: 0.35 (1/cos δ − 1) ≤ 1.2e-5 above it.
    let thin = thin.min_curvature_radius().unwrap();
    assert!((0.05..0.05 + 1.2e-5).contains(&thin), "{thin}");
}

#[test]
fn sections_that_cannot_be_turned_about_the_axis_are_refused_by_name_and_place() {
    // The paper's channel has its floor along the axis.
    let channel = Solid::new(3, scene_domain("channel"), Sweep::about_x_axis()).unwrap_err();
    assert!(
        matches!(channel, GeometryError::AxisNotCrossedSquarely { surface: 3, angle_degrees, .. } if angle_degrees < 1e-9),
        "{channel}"
    );
    assert!(
        channel
            .to_string()
            .starts_with("surface #3: the section meets the axis"),
        "{channel}"
    );
    // A disk across the axis but off it.
    let off = Solid::new(
        1,
        domain(vec![(circle(0.0, 0.2, 0.5), Role::Outer)]),
        Sweep::about_x_axis(),
    )
    .unwrap_err();
    match off {
        GeometryError::SectionNotSymmetric { surface: 1, at } => {
            assert!(
                ((at[0]).hypot(at[1] - 0.2) - 0.5).abs() < 1e-9,
                "{at:?} is not on the disk"
            )
        }
        other => panic!("{other}"),
    }
    // A pipe whose ceiling is higher than its floor is deep.
    let mut lopsided = pipe_section(0.6, 0.0);
    lopsided[1] = (
        path(
            [-3.0, 0.7],
            vec![line(3.0, 0.7)],
            None,
            Closure::InfiniteEnds,
        ),
        Role::WallRight,
    );
    let lopsided = Solid::new(1, domain(lopsided), Sweep::about_x_axis()).unwrap_err();
    assert!(
        matches!(lopsided, GeometryError::SectionNotSymmetric { at, .. } if at[1] == -0.6),
        "{lopsided}"
    );
    let bad_axis = Solid::new(
        2,
        domain(vec![(circle(0.0, 0.0, 1.0), Role::Outer)]),
        Sweep::Revolution {
            origin: Vec3::zeros(),
            axis: Vec3::new(1.0, 1.0, 0.0),
        },
    )
    .unwrap_err();
    assert!(
        matches!(bad_axis, GeometryError::BadAxis { surface: 2, .. }),
        "{bad_axis}"
    );
}

#[test]
fn obstacles_must_be_bounded_and_clear_of_every_other_wall() {
    let ball = |x: f64, y: f64, radius: f64| {
        Solid::new(
            2,
            domain(vec![(circle(0.0, 0.0, radius), Role::Outer)]),
            Sweep::Revolution {
                origin: Vec3::new(x, y, 0.0),
                axis: Vec3::x(),
            },
        )
        .unwrap()
    };
    let pipe = || revolved(domain(pipe_section(0.6, 0.0)));
    // Through the pipe's wall: named at a point of the obstacle outside the pipe or on its wall.
    let crossing = Domain3::new(pipe(), vec![ball(0.0, 0.5, 0.3)]).unwrap_err();
    match crossing {
        GeometryError::SurfacesMeet {
            surface: 2,
            other: 1,
            at,
            clearance,
        } => {
            let at = Vec3::from(at);
            assert!(((at - Vec3::new(0.0, 0.5, 0.0)).norm() - 0.3).abs() < 1e-9);
            assert!(at.y.hypot(at.z) > 0.6 - clearance, "{at:?}");
        }
        other => panic!("{other}"),
    }
    // Wholly outside it.
    let outside = Domain3::new(pipe(), vec![ball(0.0, 2.0, 0.3)]).unwrap_err();
    assert!(
        matches!(
            outside,
            GeometryError::SurfacesMeet {
                surface: 2,
                other: 1,
                ..
            }
        ),
        "{outside}"
    );
    // Two obstacles into each other.
    let overlapping =
        Domain3::new(pipe(), vec![ball(0.0, 0.0, 0.2), ball(0.3, 0.0, 0.2)]).unwrap_err();
    assert!(
        matches!(
            overlapping,
            GeometryError::SurfacesMeet {
                surface: 2,
                other: 3,
                ..
            }
        ),
        "{overlapping}"
    );
    // Apart by a tenth of their size: accepted.
    assert!(Domain3::new(pipe(), vec![ball(0.0, 0.0, 0.2), ball(0.45, 0.0, 0.2)]).is_ok());
    // A pillar along x₃ has no end.
    let pillar = Solid::new(
        2,
        domain(vec![(circle(0.0, 0.0, 0.1), Role::Outer)]),
        Sweep::Extrusion,
    )
    .unwrap();
    let unbounded = Domain3::new(pipe(), vec![pillar]).unwrap_err();
    assert_eq!(unbounded, GeometryError::ObstacleUnbounded { surface: 2 });
}
