//! The integrators by name, with their parameters.

use super::stochastic::WallRule;

/// Which integrator advances the particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// The paper's scheme: RK4 ignoring the wall, then projection.
    Rk4Projection,
    /// Projected explicit Euler, the catching-up scheme.
    ProjectedEuler,
    /// The penalty ODE with stiffness `k`.
    Penalty {
        /// Stiffness of the wall force −k d∇d.
        k: f64,
    },
    /// Error-controlled steps: the largest displacement error per step is kept below `tolerance`.
    Adaptive {
        /// Largest displacement error per step.
        tolerance: f64,
    },
    /// Event-driven Dormand–Prince 5(4): the sliding law on the active set, steps cut at each
    /// attach and detach.
    EventDriven {
        /// Largest displacement error per step.
        tolerance: f64,
    },
    /// Euler–Maruyama for the reflected SDE with noise, with this rule at the wall (see
    /// `stochastic.rs`).
    Stochastic {
        /// What happens to a particle the step puts outside Ω̄.
        wall: WallRule,
    },
}

impl Method {
    /// The names the command line and `--compare` use, the one place they are spelled.
    pub const NAMES: &'static [&'static str] = &[
        "rk4",
        "euler",
        "penalty",
        "adaptive",
        "event",
        "em-projected",
        "em-symmetrized",
        "em-half-space",
    ];

    /// The wall rules of the stochastic methods, in the order of their names.
    const WALL_RULES: [WallRule; 3] = [WallRule::Project, WallRule::Mirror, WallRule::HalfSpace];

    /// The first of [`Method::NAMES`] that is stochastic.
    const FIRST_STOCHASTIC: usize = 5;

    /// The names of the methods that integrate the dynamics with noise.
    pub fn stochastic_names() -> &'static [&'static str] {
        &Method::NAMES[Method::FIRST_STOCHASTIC..]
    }

    /// The method called `name`, with the penalty stiffness and adaptive tolerance to use if it
    /// is one of those (the event-driven method takes the same tolerance).
    pub fn from_name(name: &str, penalty_k: f64, tolerance: f64) -> Option<Method> {
        Some(match Method::NAMES.iter().position(|n| *n == name)? {
            0 => Method::Rk4Projection,
            1 => Method::ProjectedEuler,
            2 => Method::Penalty { k: penalty_k },
            3 => Method::Adaptive { tolerance },
            4 => Method::EventDriven { tolerance },
            k => Method::Stochastic {
                wall: Method::WALL_RULES[k - Method::FIRST_STOCHASTIC],
            },
        })
    }

    /// The method's name.
    pub fn name(&self) -> &'static str {
        Method::NAMES[match self {
            Method::Rk4Projection => 0,
            Method::ProjectedEuler => 1,
            Method::Penalty { .. } => 2,
            Method::Adaptive { .. } => 3,
            Method::EventDriven { .. } => 4,
            Method::Stochastic { wall } => {
                Method::FIRST_STOCHASTIC
                    + Method::WALL_RULES
                        .iter()
                        .position(|w| w == wall)
                        .expect("every wall rule has a name")
            }
        }]
    }

    /// Whether the method chooses its own steps (the others take the clock's).
    pub fn chooses_its_steps(&self) -> bool {
        self.tolerance().is_some()
    }

    /// The local error per step that a method choosing its own steps keeps to.
    pub fn tolerance(&self) -> Option<f64> {
        match self {
            Method::Adaptive { tolerance } | Method::EventDriven { tolerance } => Some(*tolerance),
            Method::Rk4Projection
            | Method::ProjectedEuler
            | Method::Penalty { .. }
            | Method::Stochastic { .. } => None,
        }
    }

    /// Whether the method integrates the dynamics with noise.
    pub fn is_stochastic(&self) -> bool {
        matches!(self, Method::Stochastic { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_reads_back_as_its_method() {
        for name in Method::NAMES {
            assert_eq!(Method::from_name(name, 10.0, 1e-6).unwrap().name(), *name);
        }
        assert_eq!(Method::from_name("rk5", 10.0, 1e-6), None);
        for name in Method::NAMES {
            let method = Method::from_name(name, 10.0, 1e-6).unwrap();
            assert_eq!(
                method.is_stochastic(),
                Method::stochastic_names().contains(name)
            );
        }
    }
}
