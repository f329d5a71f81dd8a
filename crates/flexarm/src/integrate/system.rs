//! The system of ordinary differential equations and its event functions.

/// Direction of a zero crossing of an event function g(t, y).
///
/// As a filter ([`OdeSystem::event_direction`]) it selects which crossings stop the
/// integration; in [`Stop::Event`](super::Stop::Event) it tells which one happened
/// (then only `Rising` or `Falling`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Direction {
    /// g goes from negative to zero or positive.
    Rising,
    /// g goes from positive to zero or negative.
    Falling,
    /// Either crossing (the default filter).
    #[default]
    Either,
}

impl Direction {
    /// Whether a crossing in direction `crossing` (`Rising` or `Falling`) passes this filter.
    pub fn accepts(self, crossing: Direction) -> bool {
        match self {
            Direction::Either => true,
            filter => filter == crossing,
        }
    }
}

/// A first-order system y' = f(t, y) with optional zero-crossing event functions.
///
/// `rhs` may keep scratch data in `self` (hence `&mut self`); it must not allocate if the
/// integration is to be allocation-free. Event functions g_i(t, y) are checked after each
/// accepted step (see [`Stepper::advance`](super::Stepper::advance)); a crossing that
/// passes [`event_direction`](OdeSystem::event_direction) stops the integration at the
/// located root, where the caller may reset the state and
/// [`restart`](super::Stepper::restart).
pub trait OdeSystem {
    /// Dimension n of the state y.
    fn dim(&self) -> usize;

    /// Writes f(t, y) into `dydt` (length n). Units: those of y per unit of t.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);

    /// Number of zero-crossing event functions (0 = none).
    fn event_count(&self) -> usize {
        0
    }

    /// Writes g_i(t, y) for i = 0..event_count() into `g`.
    fn events(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) {}

    /// Which crossings of g_`index` stop the integration (default: [`Direction::Either`]).
    fn event_direction(&self, _index: usize) -> Direction {
        Direction::Either
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for &mut S {
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (**self).rhs(t, y, dydt)
    }
    fn event_count(&self) -> usize {
        (**self).event_count()
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        (**self).events(t, y, g)
    }
    fn event_direction(&self, index: usize) -> Direction {
        (**self).event_direction(index)
    }
}
