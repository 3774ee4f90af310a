//! What acts in an episode.

use crate::env::Info;

/// A controller: sees the observation and the info after reset and after every control step,
/// and chooses the next action (one entry per actuator: 0 keep, 1 increase, 2 decrease).
///
/// A trained policy reads the observation; the feedback baselines read the info (tip, target,
/// forces); an open-loop plan reads neither.
pub trait Controller {
    /// A new episode starts at `obs` / `info` (the state after reset).
    fn reset(&mut self, obs: &[f64], info: &Info) {
        let _ = (obs, info);
    }

    /// Writes the action of the next control step into `action` (its length is the env's
    /// actuator count). Returns `false` to end the episode before this step (an open-loop
    /// sequence that has run out); the episode then ends neither terminated nor truncated.
    fn act(&mut self, obs: &[f64], info: &Info, action: &mut [u8]) -> bool;
}

/// An open-loop action sequence, one action per control step. Past its end it keeps (pads with
/// 0) when `pad`, else it ends the episode.
#[derive(Clone, Debug)]
pub struct OpenLoop<'a, A: AsRef<[u8]>> {
    actions: &'a [A],
    pad: bool,
    t: usize,
}

impl<'a, A: AsRef<[u8]>> OpenLoop<'a, A> {
    /// Plays `actions`, then keeps to the end of the episode.
    pub fn padded(actions: &'a [A]) -> Self {
        Self { actions, pad: true, t: 0 }
    }

    /// Plays `actions` and stops when they run out.
    pub fn exact(actions: &'a [A]) -> Self {
        Self { actions, pad: false, t: 0 }
    }
}

impl<A: AsRef<[u8]>> Controller for OpenLoop<'_, A> {
    fn reset(&mut self, _obs: &[f64], _info: &Info) {
        self.t = 0;
    }

    fn act(&mut self, _obs: &[f64], _info: &Info, action: &mut [u8]) -> bool {
        let next = self.actions.get(self.t);
        self.t += 1;
        match next {
            Some(a) => {
                let a = a.as_ref();
                for (i, slot) in action.iter_mut().enumerate() {
                    *slot = a.get(i).copied().unwrap_or(0);
                }
                true
            }
            None if self.pad => {
                action.fill(0);
                true
            }
            None => false,
        }
    }
}
