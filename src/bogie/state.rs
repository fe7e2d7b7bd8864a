//! Layout of the 26 first-order states (spec `bogie-model.md`, "Degrees of freedom and
//! state vector") and the names the engine uses for them.

/// Number of first-order states.
pub const STATES: usize = 26;

/// The three rigid bodies of the bogie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Body {
    /// Front wheelset (q1..q4, spin β̇f).
    Front,
    /// Rear wheelset (q5..q8, spin β̇r).
    Rear,
    /// Bogie frame (q9..q12).
    Frame,
}

impl Body {
    pub const ALL: [Body; 3] = [Body::Front, Body::Rear, Body::Frame];
    pub const WHEELSETS: [Body; 2] = [Body::Front, Body::Rear];

    /// Index of the body's lateral position in the state vector.
    #[inline]
    pub const fn base(self) -> usize {
        match self {
            Body::Front => 0,
            Body::Rear => 8,
            Body::Frame => 16,
        }
    }

    /// Index of the wheelset's spin perturbation β̇; `None` for the frame.
    #[inline]
    pub const fn spin_index(self) -> Option<usize> {
        match self {
            Body::Front => Some(24),
            Body::Rear => Some(25),
            Body::Frame => None,
        }
    }

    pub const fn name(self) -> &'static str {
        match self {
            Body::Front => "front",
            Body::Rear => "rear",
            Body::Frame => "frame",
        }
    }

    pub fn from_name(name: &str) -> Option<Body> {
        Body::ALL.into_iter().find(|b| b.name() == name)
    }

    /// Every state index that belongs to this body (positions, velocities, spin).
    pub fn state_indices(self) -> impl Iterator<Item = usize> {
        (self.base()..self.base() + 8).chain(self.spin_index())
    }
}

/// The four positional coordinates of a body, in state-vector order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Coordinate {
    /// Lateral displacement y \[m\].
    Lateral,
    /// Vertical displacement z \[m\].
    Vertical,
    /// Yaw angle ψ \[rad\].
    Yaw,
    /// Roll angle φ \[rad\].
    Roll,
}

impl Coordinate {
    pub const ALL: [Coordinate; 4] = [
        Coordinate::Lateral,
        Coordinate::Vertical,
        Coordinate::Yaw,
        Coordinate::Roll,
    ];

    /// The spec's symbol, as used in output names (`front.psi`).
    pub const fn symbol(self) -> &'static str {
        match self {
            Coordinate::Lateral => "y",
            Coordinate::Vertical => "z",
            Coordinate::Yaw => "psi",
            Coordinate::Roll => "phi",
        }
    }

    pub fn from_symbol(symbol: &str) -> Option<Coordinate> {
        Coordinate::ALL.into_iter().find(|c| c.symbol() == symbol)
    }

    pub const fn unit(self) -> &'static str {
        match self {
            Coordinate::Lateral | Coordinate::Vertical => "m",
            Coordinate::Yaw | Coordinate::Roll => "rad",
        }
    }

    const fn offset(self) -> usize {
        match self {
            Coordinate::Lateral => 0,
            Coordinate::Vertical => 2,
            Coordinate::Yaw => 4,
            Coordinate::Roll => 6,
        }
    }
}

/// State index of a body's position coordinate.
#[inline]
pub const fn position_index(body: Body, coordinate: Coordinate) -> usize {
    body.base() + coordinate.offset()
}

/// State index of a body's velocity coordinate.
#[inline]
pub const fn velocity_index(body: Body, coordinate: Coordinate) -> usize {
    position_index(body, coordinate) + 1
}

/// Names of the 26 states in state-vector order: `front.y`, `front.y_dot`, …,
/// `front.beta_dot`, `rear.beta_dot`.
pub fn state_names() -> Vec<String> {
    let mut names = Vec::with_capacity(STATES);
    for body in Body::ALL {
        for c in Coordinate::ALL {
            names.push(format!("{}.{}", body.name(), c.symbol()));
            names.push(format!("{}.{}_dot", body.name(), c.symbol()));
        }
    }
    for body in Body::WHEELSETS {
        names.push(format!("{}.beta_dot", body.name()));
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_matches_the_spec_table() {
        assert_eq!(position_index(Body::Front, Coordinate::Lateral), 0);
        assert_eq!(velocity_index(Body::Front, Coordinate::Roll), 7);
        assert_eq!(position_index(Body::Rear, Coordinate::Lateral), 8);
        assert_eq!(position_index(Body::Frame, Coordinate::Yaw), 20);
        assert_eq!(velocity_index(Body::Frame, Coordinate::Roll), 23);
        assert_eq!(Body::Front.spin_index(), Some(24));
        assert_eq!(Body::Rear.spin_index(), Some(25));
        let names = state_names();
        assert_eq!(names.len(), STATES);
        assert_eq!(names[5], "front.psi_dot");
        assert_eq!(names[16], "frame.y");
        assert_eq!(names[25], "rear.beta_dot");
    }

    #[test]
    fn body_indices_partition_the_state() {
        let mut seen = [false; STATES];
        for body in Body::ALL {
            for i in body.state_indices() {
                assert!(!seen[i], "index {i} twice");
                seen[i] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
    }
}
