//! The one auto-reset rule of every vectorised environment (Stable-Baselines3's `VecEnv`,
//! Gymnasium's `AutoresetMode`): [`crate::env::VecEnv`] and [`crate::rl::Vectorized`] both step
//! each environment through [`step`].

/// When an env whose episode has ended is reset (Gymnasium's `AutoresetMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AutoReset {
    /// In the step that ends the episode; the last observation goes to the result's final
    /// observation and the result's observation is the next episode's first.
    #[default]
    SameStep,
    /// In the following step, which then only resets that env (its action is ignored).
    NextStep,
}

/// One environment as the rule sees it.
pub trait Episodic {
    /// An action.
    type Action: ?Sized;
    /// An observation.
    type Obs;
    /// What one step returns (observation, reward, flags, final observation).
    type Out;
    /// A step's failure.
    type Error;
    /// Whether the episode has ended (and not been reset).
    fn needs_reset(&self) -> bool;
    /// One step.
    fn step_env(&mut self, action: &Self::Action) -> Result<Self::Out, Self::Error>;
    /// A reset without a seed (the env's generator continues).
    fn reset_env(&mut self) -> Result<Self::Obs, Self::Error>;
    /// Whether `out` ended the episode.
    fn done(out: &Self::Out) -> bool;
    /// `out` after a same-step reset: its observation becomes the final one, `first` its observation.
    fn with_next_episode(out: &mut Self::Out, first: Self::Obs);
    /// The result of a next-step reset: `first`, zero reward, both flags false.
    fn reset_only(first: Self::Obs) -> Self::Out;
}

/// Steps `env` under `mode`'s rule.
pub fn step<E: Episodic>(mode: AutoReset, env: &mut E, action: &E::Action) -> Result<E::Out, E::Error> {
    if mode == AutoReset::NextStep && env.needs_reset() {
        let first = env.reset_env()?;
        return Ok(E::reset_only(first));
    }
    let mut out = env.step_env(action)?;
    if mode == AutoReset::SameStep && E::done(&out) {
        let first = env.reset_env()?;
        E::with_next_episode(&mut out, first);
    }
    Ok(out)
}
