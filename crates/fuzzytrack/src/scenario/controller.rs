//! A scenario's controller, built: one enum over every controller a scenario can name, so that
//! the loop calls it through a `match` the compiler can inline (static dispatch) instead of a
//! `dyn Controller` vtable. It carries the scenario's name for the controller.

use crate::control::{ControlInput, Controller, Ctc, Flc, FuzzyPd, Pd, PdGravity, Smc};
use crate::model::Robot;

/// A controller of a scenario, built from its [`super::ControllerSpec`] by
/// [`super::NamedController::instantiate`], under the scenario's name.
#[derive(Debug, Clone)]
pub struct ScenarioController {
    name: String,
    law: Law,
}

/// The control law.
#[derive(Debug, Clone)]
pub(super) enum Law {
    Pd(Pd),
    Flc(Flc),
    FuzzyPd(FuzzyPd),
    PdGravity(PdGravity<Robot>),
    Ctc(Ctc<Robot>),
    Smc(Smc<Robot>),
}

/// Calls `$call` on the law inside `$law`, whichever it is.
macro_rules! each_law {
    ($law:expr, $c:ident => $call:expr) => {
        match $law {
            Law::Pd($c) => $call,
            Law::Flc($c) => $call,
            Law::FuzzyPd($c) => $call,
            Law::PdGravity($c) => $call,
            Law::Ctc($c) => $call,
            Law::Smc($c) => $call,
        }
    };
}

impl ScenarioController {
    pub(super) fn new(name: String, law: impl Into<Law>) -> Self {
        Self {
            name,
            law: law.into(),
        }
    }
}

macro_rules! law_from {
    ($($variant:ident($ty:ty)),*) => {
        $(impl From<$ty> for Law {
            fn from(c: $ty) -> Self {
                Self::$variant(c)
            }
        })*
    };
}

law_from!(
    Pd(Pd),
    Flc(Flc),
    FuzzyPd(FuzzyPd),
    PdGravity(PdGravity<Robot>),
    Ctc(Ctc<Robot>),
    Smc(Smc<Robot>)
);

impl Controller for ScenarioController {
    fn name(&self) -> &str {
        &self.name
    }
    fn dof(&self) -> usize {
        each_law!(&self.law, c => c.dof())
    }
    fn reset(&mut self) {
        each_law!(&mut self.law, c => c.reset());
    }
    #[inline]
    fn update(&mut self, input: &ControlInput<'_>, command: &mut [f64]) {
        each_law!(&mut self.law, c => c.update(input, command));
    }
    fn internal_names(&self) -> &'static [&'static str] {
        each_law!(&self.law, c => c.internal_names())
    }
    #[inline]
    fn internals(&self, out: &mut [f64]) {
        each_law!(&self.law, c => c.internals(out));
    }
}
