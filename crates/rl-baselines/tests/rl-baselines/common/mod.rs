//! Test problems with known answers, shared by the integration tests.

#![allow(dead_code)]

/// A deterministic chain of `LEN` states: action 1 moves right, action 0 moves left (staying at 0).
/// Moving right from the last non-terminal state `LEN - 2` ends the episode with reward 1; every other reward is 0.
pub struct Chain;

impl Chain {
    /// The number of states, the last one terminal.
    pub const LEN: usize = 8;
    /// The discount used with it.
    pub const GAMMA: f64 = 0.9;

    /// `(reward, next state or None when terminal)` for action `a` in state `s`.
    pub fn step(s: usize, a: usize) -> (f64, Option<usize>) {
        if a == 1 {
            if s + 1 == Self::LEN - 1 {
                (1.0, None)
            } else {
                (0.0, Some(s + 1))
            }
        } else {
            (0.0, Some(s.saturating_sub(1)))
        }
    }

    /// The optimal value of a non-terminal state: γ^(steps to the reward − 1).
    pub fn v_star(s: usize) -> f64 {
        Self::GAMMA.powi((Self::LEN - 2 - s) as i32)
    }

    /// The optimal action value Q*(s, a).
    pub fn q_star(s: usize, a: usize) -> f64 {
        match Self::step(s, a) {
            (r, None) => r,
            (r, Some(next)) => r + Self::GAMMA * Self::v_star(next),
        }
    }
}

/// Mountain car (Sutton & Barto 2018, example 10.1), actions 0, 1, 2 for throttle −1, 0, +1.
#[derive(Debug, Clone, Copy)]
pub struct MountainCar {
    /// Position, in [−1.2, 0.5].
    pub x: f64,
    /// Velocity, in [−0.07, 0.07].
    pub v: f64,
}

impl MountainCar {
    /// Steps one action; true when the goal (x ≥ 0.5) is reached.
    pub fn step(&mut self, action: usize) -> bool {
        let throttle = action as f64 - 1.0;
        self.v = (self.v + 0.001 * throttle - 0.0025 * (3.0 * self.x).cos()).clamp(-0.07, 0.07);
        self.x += self.v;
        if self.x <= -1.2 {
            self.x = -1.2;
            self.v = 0.0;
        }
        self.x >= 0.5
    }

    /// The state as the learner's input.
    pub fn input(&self) -> [f64; 2] {
        [self.x, self.v]
    }
}
