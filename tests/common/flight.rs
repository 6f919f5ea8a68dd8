//! A closed form through a contact, shared by the verification of every integrator and of the
//! event-driven reference.
//!
//! One particle in the unit disk under the constant force F = |F|(cos θ_F, sin θ_F). It flies
//! straight, x(t) = x₀ + tF, until |x| = 1 at t*; from there its angle solves
//! θ' = −|F| sin(θ − θ_F), i.e. tan((θ − θ_F)/2) = tan((θ* − θ_F)/2) e^{−|F|(t − t*)}.

use confine::physics::geometry::{Contour, Domain, Role};
use confine::physics::Vec2;

pub const F_NORM: f64 = 2.0;
pub const THETA_F: f64 = 0.7;
/// The horizon the tests measure at: the particle has slid for about a time unit.
pub const END: f64 = 1.5;

/// F.
pub fn drive() -> Vec2 {
    F_NORM * Vec2::new(THETA_F.cos(), THETA_F.sin())
}

/// x₀.
pub fn start() -> Vec2 {
    Vec2::new(-0.3, 0.2)
}

/// The time of the contact, and the exact position at time t.
pub fn closed_form(t: f64) -> (f64, Vec2) {
    let (x0, f) = (start(), drive());
    // |x₀ + t* F|² = 1, the positive root.
    let (a, b, c) = (f.norm_squared(), x0.dot(&f), x0.norm_squared() - 1.0);
    let contact = (-b + (b * b - a * c).sqrt()) / a;
    if t <= contact {
        return (contact, x0 + t * f);
    }
    let hit = x0 + contact * f;
    let theta_hit = hit.y.atan2(hit.x);
    let half = ((theta_hit - THETA_F) / 2.0).tan() * (-F_NORM * (t - contact)).exp();
    let theta = THETA_F + 2.0 * half.atan();
    (contact, Vec2::new(theta.cos(), theta.sin()))
}

/// Ω = the unit disk.
pub fn unit_disk() -> Domain {
    Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap()
}
