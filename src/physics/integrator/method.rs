//! The integrators by name, with their parameters.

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
}

impl Method {
    /// The names the command line and `--compare` use, the one place they are spelled.
    pub const NAMES: &'static [&'static str] = &["rk4", "euler", "penalty", "adaptive", "event"];

    /// The method called `name`, with the penalty stiffness and adaptive tolerance to use if it
    /// is one of those (the event-driven method takes the same tolerance).
    pub fn from_name(name: &str, penalty_k: f64, tolerance: f64) -> Option<Method> {
        Some(match Method::NAMES.iter().position(|n| *n == name)? {
            0 => Method::Rk4Projection,
            1 => Method::ProjectedEuler,
            2 => Method::Penalty { k: penalty_k },
            3 => Method::Adaptive { tolerance },
            _ => Method::EventDriven { tolerance },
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
            Method::Rk4Projection | Method::ProjectedEuler | Method::Penalty { .. } => None,
        }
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
    }
}
