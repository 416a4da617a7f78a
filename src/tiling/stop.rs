//! A caller's request to stop a tiling early: the viewer's Cancel, or a newer parameter change
//! that makes the running tiling stale.

use std::fmt;
use std::sync::Arc;

/// Asked between the steps of the searches (the psi search's steps, the rate-distortion tiler's
/// lambda steps, dynamic and refit rounds, polish prices and descent sweeps); a search asked to stop
/// returns [`crate::Error::Stopped`] at its next step instead of finishing. The default never
/// stops.
#[derive(Clone, Default)]
pub struct Stop(Option<Arc<dyn Fn() -> bool + Send + Sync>>);

impl Stop {
    /// Stops once `asked` returns true.
    pub fn when(asked: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        Stop(Some(Arc::new(asked)))
    }

    pub fn requested(&self) -> bool {
        self.0.as_ref().is_some_and(|asked| asked())
    }
}

impl fmt::Debug for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() { "Stop(when)" } else { "Stop(never)" })
    }
}
