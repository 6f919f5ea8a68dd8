//! Wall contact of every particle, step by step: whether it is inside Ω, on ∂Ω and pushed
//! outward (the projection P is active: it slides), or on ∂Ω and free to leave (F·ν ≤ 0), and
//! the moments it attaches to and detaches from the wall.
//!
//! Proposition 2.5 of the paper: a particle leaves ∂Ω only with F·ν = 0 and velocity F, i.e.
//! tangentially. The angle between a detaching particle's step and the wall's tangent is
//! therefore reported with every detach event: for the discrete scheme it is O(Δt), and a large
//! one points at a time step too large for the local geometry or forces. The event-driven
//! integrator ends a step where a particle leaves, so for it the angle is that of the velocity F
//! at the particle's last state on ∂Ω: its steps afterwards are long and curved, and their
//! chords would show an angle the flow does not have.

use crate::physics::geometry::{Walls, ON_WALL_TOLERANCE};
use crate::physics::vectors::{Forces, Positions, Vector};
use rayon::prelude::*;

/// Detach angles above this many degrees are reported as warnings.
pub const DETACH_ANGLE_WARNING_DEGREES: f64 = 10.0;

/// Where a particle is with respect to ∂Ω.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactState {
    /// In the open set Ω.
    Interior,
    /// On ∂Ω with F·ν > 0: the wall holds the particle and it slides along it.
    Sliding,
    /// On ∂Ω with F·ν ≤ 0: nothing holds it there, it is about to leave.
    Detaching,
}

impl ContactState {
    /// Whether the particle is on ∂Ω.
    pub fn on_wall(self) -> bool {
        self != ContactState::Interior
    }
}

/// What happened at the wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The particle reached ∂Ω in the step that led to this state.
    Attach,
    /// The particle left ∂Ω in the step that led to this state; `angle_degrees` is the angle
    /// between its displacement in that step (or its velocity where it left, see
    /// [`LeaveAngle`]) and the wall's tangent there.
    Detach {
        /// Angle of the last step to the wall's tangent.
        angle_degrees: f64,
        /// Whether a large angle is a sign of too large a step. Always for the time-stepping
        /// schemes, whose steps leave the wall at any angle after a projection; for the
        /// event-driven method only after the wall held the particle (Prop. 2.5): one that
        /// started on ∂Ω with F pointing inward leaves at F's angle, as the flow does.
        blames_the_step: bool,
    },
}

/// A particle reaching or leaving ∂Ω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent<const D: usize = 2> {
    /// The particle.
    pub particle: usize,
    /// Attach or detach.
    pub kind: EventKind,
    /// Where it reached the wall, or the wall point it left from.
    pub position: Vector<D>,
}

/// What the angle of a detach event measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LeaveAngle {
    /// The displacement of the step that left ∂Ω (the time-stepping schemes).
    #[default]
    OfTheStep,
    /// The velocity F at the last state on ∂Ω (the event-driven integrator, whose steps end
    /// where particles leave).
    OfTheVelocity,
}

/// Per-particle contact states and the events between consecutive states.
#[derive(Debug, Clone, Default)]
pub struct ContactTracker<const D: usize = 2> {
    leave_angle: LeaveAngle,
    states: Vec<ContactState>,
    /// Outward normal at each particle's wall point (meaningful for particles on the wall).
    normals: Vec<Vector<D>>,
    previous: Positions<D>,
    /// F at the previous state, kept for [`LeaveAngle::OfTheVelocity`].
    previous_force: Forces<D>,
    /// For [`LeaveAngle::OfTheVelocity`]: F and the normal at the state where a sliding
    /// particle was let go (F·ν reached 0), for the detach it leads to.
    let_go: Vec<Option<(Vector<D>, Vector<D>)>>,
    /// Whether each particle on ∂Ω has slid during its stay there.
    slid: Vec<bool>,
    events: Vec<ContactEvent<D>>,
    max_push: f64,
    initialised: bool,
}

impl<const D: usize> ContactTracker<D> {
    /// No particles tracked yet; detach angles of the step that left.
    pub fn new() -> ContactTracker<D> {
        ContactTracker::default()
    }

    /// No particles tracked yet; detach angles measured as `leave_angle` says.
    pub fn measuring(leave_angle: LeaveAngle) -> ContactTracker<D> {
        ContactTracker {
            leave_angle,
            ..ContactTracker::default()
        }
    }

    /// Classifies every particle at positions `pos` under forces `force` and records the
    /// attach and detach events since the previous call.
    pub fn update(&mut self, domain: &dyn Walls<D>, pos: &Positions<D>, force: &Forces<D>) {
        let n = pos.len();
        let classified: Vec<(ContactState, Vector<D>, f64)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let b = domain.nearest(pos.get(i));
                if b.signed_distance <= -ON_WALL_TOLERANCE {
                    return (ContactState::Interior, b.normal, 0.0);
                }
                let push = force.get(i).dot(&b.normal);
                let state = if push > 0.0 {
                    ContactState::Sliding
                } else {
                    ContactState::Detaching
                };
                (state, b.normal, push)
            })
            .collect();
        self.events.clear();
        self.max_push = classified
            .iter()
            .filter(|c| c.0 == ContactState::Sliding)
            .map(|c| c.2)
            .fold(0.0, f64::max);
        if !self.initialised {
            self.let_go = vec![None; n];
            self.slid = vec![false; n];
        }
        if self.initialised {
            for (i, &(state, normal, _)) in classified.iter().enumerate() {
                let was = self.states[i];
                if !was.on_wall() && state.on_wall() {
                    self.events.push(ContactEvent {
                        particle: i,
                        kind: EventKind::Attach,
                        position: pos.get(i),
                    });
                } else if was.on_wall() && !state.on_wall() {
                    let from = self.previous.get(i);
                    let (step, normal) = match self.leave_angle {
                        LeaveAngle::OfTheStep => (pos.get(i) - from, self.normals[i]),
                        LeaveAngle::OfTheVelocity => {
                            self.let_go[i].unwrap_or((self.previous_force.get(i), self.normals[i]))
                        }
                    };
                    let along_normal = step.dot(&normal).abs();
                    let along_wall = (step - step.dot(&normal) * normal).norm();
                    self.events.push(ContactEvent {
                        particle: i,
                        kind: EventKind::Detach {
                            angle_degrees: along_normal.atan2(along_wall).to_degrees(),
                            blames_the_step: self.slid[i]
                                || self.leave_angle == LeaveAngle::OfTheStep,
                        },
                        position: from,
                    });
                }
                if self.leave_angle == LeaveAngle::OfTheVelocity
                    && was == ContactState::Sliding
                    && state == ContactState::Detaching
                {
                    self.let_go[i] = Some((force.get(i), normal));
                }
            }
        }
        for (i, &(state, _, _)) in classified.iter().enumerate() {
            match state {
                ContactState::Interior => {
                    self.slid[i] = false;
                    self.let_go[i] = None;
                }
                ContactState::Sliding => {
                    self.slid[i] = true;
                    self.let_go[i] = None;
                }
                ContactState::Detaching => {}
            }
        }
        self.states = classified.iter().map(|c| c.0).collect();
        self.normals = classified.iter().map(|c| c.1).collect();
        self.previous.clone_from(pos);
        if self.leave_angle == LeaveAngle::OfTheVelocity {
            self.previous_force.clone_from(force);
        }
        self.initialised = true;
    }

    /// Every particle's state.
    pub fn states(&self) -> &[ContactState] {
        &self.states
    }

    /// The events of the last step.
    pub fn events(&self) -> &[ContactEvent<D>] {
        &self.events
    }

    /// Particles on ∂Ω.
    pub fn on_boundary(&self) -> usize {
        self.states.iter().filter(|s| s.on_wall()).count()
    }

    /// Attach events in the last step.
    pub fn attached(&self) -> usize {
        self.events
            .iter()
            .filter(|e| e.kind == EventKind::Attach)
            .count()
    }

    /// Detach events in the last step.
    pub fn detached(&self) -> usize {
        self.events.len() - self.attached()
    }

    /// Outward normal at particle `i`'s nearest wall point.
    pub fn normal(&self, i: usize) -> Vector<D> {
        self.normals[i]
    }

    /// Largest F·ν among sliding particles (0 when none slides).
    pub fn max_push(&self) -> f64 {
        self.max_push
    }
}
