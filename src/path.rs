//! Planned reduction paths: a start pose and a sequence of actions (Li et al. 2015, Table 1).
//!
//! Each action translates the distal fragment along a fixed axis of B, or rotates it about a fixed
//! axis of B through a pivot that moves with the fragment (a point given in A). Its progress
//! `s(t)` follows a velocity profile with the action's cruise speed:
//!
//! ```text
//!   constant      s = V t                      T = S / V   (the paper: a velocity step at each end)
//!   trapezoidal   ramps of duration t_b        T = S / V + t_b, |s''| = V / t_b   (default)
//!   quintic       s = S (10τ³ - 15τ⁴ + 6τ⁵)    T = 1.875 S / V, peak speed V, τ = t / T
//! ```
//!
//! For a rotation by `θ(t)` about unit axis `k` through the pivot `p` (in B, fixed during the
//! action): `R(t) = Rot(k, θ) R_0`, `c(t) = p + Rot(k, θ)(c_0 - p)`, `ω = θ' k`,
//! `v = ω × (c - p)`, `dω/dt = θ'' k`, `dv/dt = θ'' k × (c - p) + ω × (ω × (c - p))`.
//!
//! A combined move with progress `σ(t)` in [0, 1], pivot displacement `Δ` and rotation vector
//! `θ` (both in B): `p(σ) = p_0 + σ Δ`, `R = exp(σ [θ]×) R_0`, `c = p + exp(σ [θ]×)(c_0 - p_0)`,
//! `ω = σ' θ`, `v = σ' Δ + ω × (c - p)`, `dω/dt = σ'' θ`,
//! `dv/dt = σ'' Δ + σ'' θ × (c - p) + ω × (ω × (c - p))`.

use crate::mechanics::pose::{Acceleration, Pose, Twist};
use nalgebra::{Unit, UnitQuaternion, Vector3};

/// How an action moves the fragment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Translation along a fixed unit direction of B.
    Translate(Unit<Vector3<f64>>),
    /// Rotation about a fixed unit axis of B (right-hand rule) through the pivot.
    Rotate(Unit<Vector3<f64>>),
    /// Translation of the pivot and rotation about it at once, along the geodesic of
    /// R³ × SO(3): progress `σ` runs from 0 to 1 (the action's `amount` is 1, its `speed` in
    /// 1/s), the pivot moves by `σ Δ`, the orientation by `exp(σ [θ]×)`.
    Move {
        /// Total displacement `Δ` of the pivot, in B (m).
        translation: Vector3<f64>,
        /// Total rotation vector `θ` (axis times angle), in B (rad).
        rotation: Vector3<f64>,
    },
}

impl Motion {
    /// The action kind of this motion (the `action_kind` column of `timeseries.csv`).
    pub fn kind(&self) -> crate::schema::ActionKind {
        use crate::schema::ActionKind;
        match self {
            Motion::Translate(_) => ActionKind::Translate,
            Motion::Rotate(_) => ActionKind::Rotate,
            Motion::Move { .. } => ActionKind::Move,
        }
    }
}

/// The speed profile of one action.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Profile {
    /// Constant speed from start to end (the paper's Table 1): infinite acceleration at the ends.
    Constant,
    /// Constant acceleration ramps of `accel_time_s` at each end, cruise at the action speed.
    Trapezoidal {
        /// Ramp duration (s), > 0.
        accel_time_s: f64,
    },
    /// Minimum-jerk quintic with the action speed as its peak speed.
    Quintic,
}

/// One action of the path.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// Human-readable label ("stretch along the axis").
    pub label: String,
    /// Translation or rotation, with its axis.
    pub motion: Motion,
    /// Amount (m or rad), > 0.
    pub amount: f64,
    /// Cruise speed (m/s or rad/s), > 0.
    pub speed: f64,
    /// Speed profile.
    pub profile: Profile,
}

/// Scalar progress of an action at a time: value, rate and second derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Progress {
    s: f64,
    ds: f64,
    dds: f64,
}

impl Action {
    /// The trapezoid's ramp time and cruise speed, falling back to a triangle when the action is
    /// too short to reach its speed.
    fn ramp(&self, accel_time: f64) -> (f64, f64) {
        let accel = self.speed / accel_time;
        if self.amount >= self.speed * accel_time {
            (accel_time, self.speed)
        } else {
            let tb = (self.amount / accel).sqrt();
            (tb, accel * tb)
        }
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        match self.profile {
            Profile::Constant => self.amount / self.speed,
            Profile::Trapezoidal { accel_time_s } => {
                let (tb, v) = self.ramp(accel_time_s);
                self.amount / v + tb
            }
            Profile::Quintic => 1.875 * self.amount / self.speed,
        }
    }

    /// Start times (s from the action's start) of its smooth pieces: `[0]` for the constant
    /// and quintic profiles, `[0, t_b, T - t_b]` for a trapezoid (`[0, t_b]` for a triangle).
    /// Piece `j` runs from entry `j` to entry `j + 1` (or to the action's end).
    fn piece_starts(&self) -> Vec<f64> {
        match self.profile {
            Profile::Trapezoidal { accel_time_s } => {
                let (tb, _) = self.ramp(accel_time_s);
                let t = self.duration();
                if t - 2.0 * tb > 1e-12 {
                    vec![0.0, tb, t - tb]
                } else {
                    vec![0.0, tb]
                }
            }
            Profile::Constant | Profile::Quintic => vec![0.0],
        }
    }

    /// Progress at `tau` (s into the action) on its smooth piece `piece` (see
    /// [`Self::piece_starts`]): the piece's own polynomial, whatever side of the piece's ends
    /// `tau` lies on, so that a solver restarted at a breakpoint meets the new piece's
    /// acceleration from its first evaluation on, even when `tau` was rounded one ulp short.
    /// `tau` is clamped to the action's interval.
    fn progress_in(&self, piece: usize, tau: f64) -> Progress {
        let t_end = self.duration();
        // max/min rather than clamp: no panic even if a degenerate action gave a NaN duration.
        let t = tau.max(0.0).min(t_end);
        match self.profile {
            Profile::Constant => Progress {
                s: self.speed * t,
                ds: self.speed,
                dds: 0.0,
            },
            Profile::Trapezoidal { accel_time_s } => {
                let (tb, v) = self.ramp(accel_time_s);
                let a = v / tb;
                let last = self.piece_starts().len() - 1;
                if piece == 0 {
                    Progress {
                        s: 0.5 * a * t * t,
                        ds: a * t,
                        dds: a,
                    }
                } else if piece < last {
                    Progress {
                        s: 0.5 * a * tb * tb + v * (t - tb),
                        ds: v,
                        dds: 0.0,
                    }
                } else {
                    let r = t_end - t;
                    Progress {
                        s: self.amount - 0.5 * a * r * r,
                        ds: a * r,
                        dds: -a,
                    }
                }
            }
            Profile::Quintic => {
                let x = t / t_end;
                let (x2, x3) = (x * x, x * x * x);
                Progress {
                    s: self.amount * (10.0 * x3 - 15.0 * x3 * x + 6.0 * x3 * x2),
                    ds: self.amount * (30.0 * x2 - 60.0 * x3 + 30.0 * x3 * x) / t_end,
                    dds: self.amount * (60.0 * x - 180.0 * x2 + 120.0 * x3) / (t_end * t_end),
                }
            }
        }
    }
}

/// One smooth piece of a path: within `[start, end]` the motion is a polynomial of time (a
/// rotation: of the angle), so every derivative is continuous. Pieces are what a solver
/// integrates between restarts; their start times are the path's breakpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// 0-based action.
    pub action: usize,
    /// 0-based piece within the action (for a trapezoid: 0 ramp up, 1 cruise, 2 ramp down).
    pub index: usize,
    /// Start time (s), exactly the breakpoint that [`PlannedPath::breakpoints`] reports.
    pub start: f64,
    /// End time (s), the next piece's start (or the path's end).
    pub end: f64,
}

/// The motion at one instant of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// 0-based index of the current action.
    pub action: usize,
    /// Progress within that action (m or rad).
    pub progress: f64,
    /// Pose of A in B.
    pub pose: Pose,
    /// Twist `u = [v; ω]`.
    pub twist: Twist,
    /// `du/dt`.
    pub accel: Acceleration,
}

/// A start pose, a pivot fixed in A, and the actions, executed one after another.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedPath {
    /// Pose at t = 0.
    pub start: Pose,
    /// Pivot of rotations, a point of A (m).
    pub pivot: Vector3<f64>,
    /// The actions in order.
    pub actions: Vec<Action>,
    /// How the actions combine.
    pub sequence: Sequence,
    /// Pose at the start of each action (derived).
    action_starts: Vec<Pose>,
    /// Start time of each action, plus the end time (s).
    times: Vec<f64>,
    /// The smooth pieces in time order (derived); their starts are the breakpoints.
    pieces: Vec<Piece>,
}

/// One output sample: a time and the action it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub time: f64,
    /// 0-based action index.
    pub action: usize,
}

/// How the actions of a path combine (Table 1 can be read either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sequence {
    /// One after another: each action starts where the previous one ended (default).
    #[default]
    Cumulative,
    /// Each action from the common start pose: the pose jumps back to the start at every action
    /// boundary (inverse dynamics only; Figs. 4-7 of the paper plot each action from zero).
    Independent,
}

impl PlannedPath {
    /// Build a cumulative path; action start poses and times are derived here.
    pub fn new(start: Pose, pivot: Vector3<f64>, actions: Vec<Action>) -> Self {
        Self::with_sequence(start, pivot, actions, Sequence::Cumulative)
    }

    /// Build a path whose actions combine as `sequence` says.
    pub fn with_sequence(
        start: Pose,
        pivot: Vector3<f64>,
        actions: Vec<Action>,
        sequence: Sequence,
    ) -> Self {
        let mut path = PlannedPath {
            start,
            pivot,
            actions,
            sequence,
            action_starts: Vec::new(),
            times: vec![0.0],
            pieces: Vec::new(),
        };
        let mut pose = start;
        for k in 0..path.actions.len() {
            path.action_starts.push(pose);
            let duration = path.actions[k].duration();
            if sequence == Sequence::Cumulative {
                let last_piece = path.actions[k].piece_starts().len() - 1;
                pose = path.pose_in_action(k, last_piece, duration).pose;
            }
            let end = path.times[k] + duration;
            path.times.push(end);
            let t0 = path.times[k];
            let starts = path.actions[k].piece_starts();
            for (j, &tau) in starts.iter().enumerate() {
                // The same floats start a piece, end the one before, and are the breakpoints.
                let start = if j == 0 { t0 } else { t0 + tau };
                let stop = starts.get(j + 1).map_or(end, |&next| t0 + next);
                path.pieces.push(Piece {
                    action: k,
                    index: j,
                    start,
                    end: stop,
                });
            }
        }
        path
    }

    /// The smooth pieces of the path, in time order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Index into [`Self::pieces`] of the piece that holds `t` (s): the last one that starts at
    /// or before `t` (so at a breakpoint, the piece that starts there), or the first one.
    /// Decided by comparing `t` with the very floats that [`Self::breakpoints`] returns.
    pub fn piece_at(&self, t: f64) -> usize {
        self.pieces.iter().rposition(|p| p.start <= t).unwrap_or(0)
    }

    /// Index into [`Self::pieces`] of the piece of action `k` that holds `t` (s): as
    /// [`Self::piece_at`] within the action (its last piece at the action's end, its first one
    /// before its start).
    fn piece_in_action(&self, k: usize, t: f64) -> usize {
        let first = self.pieces.iter().position(|p| p.action == k).unwrap_or(0);
        let last = self
            .pieces
            .iter()
            .rposition(|p| p.action == k)
            .unwrap_or(first);
        (first..=last)
            .rev()
            .find(|&i| self.pieces[i].start <= t)
            .unwrap_or(first)
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Start and end time (s) of action `k`.
    pub fn action_interval(&self, k: usize) -> (f64, f64) {
        (self.times[k], self.times[k + 1])
    }

    /// Every time where the motion is not smooth: action boundaries and ramp ends (s).
    /// These are the start times of [`Self::pieces`], then the end: the same floats that
    /// select a piece in [`Self::piece_at`], so a solver that stops at a breakpoint and
    /// evaluates the path there is already in the next piece.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut out: Vec<f64> = self.pieces.iter().map(|p| p.start).collect();
        out.push(self.duration());
        out
    }

    /// Sample times at `rate_hz`, per action, with both ends of every action as exact samples
    /// (the last sample of action k and the first of action k+1 share a time).
    pub fn samples(&self, rate_hz: f64) -> Vec<Sample> {
        let dt = 1.0 / rate_hz;
        let mut out = Vec::new();
        for k in 0..self.actions.len() {
            let (t0, t1) = self.action_interval(k);
            out.push(Sample {
                time: t0,
                action: k,
            });
            // Grid points of the global grid strictly inside (t0, t1).
            let mut i = (t0 / dt).floor() as i64 + 1;
            loop {
                let t = i as f64 * dt;
                if t >= t1 - 1e-9 * dt {
                    break;
                }
                if t > t0 + 1e-9 * dt {
                    out.push(Sample { time: t, action: k });
                }
                i += 1;
            }
            out.push(Sample {
                time: t1,
                action: k,
            });
        }
        out
    }

    /// The time (s) at which action `k` reaches `progress` (m or rad), by bisection on the
    /// monotone profile (to 1e-14 of the action's duration).
    pub fn progress_time(&self, k: usize, progress: f64) -> f64 {
        let action = &self.actions[k];
        let (mut lo, mut hi) = (0.0, action.duration());
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            let piece = self.pieces[self.piece_in_action(k, self.times[k] + mid)].index;
            if action.progress_in(piece, mid).s < progress {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.times[k] + 0.5 * (lo + hi)
    }

    /// The motion at time `t` (s) in action `k` (clamped to that action's interval; at an
    /// inner breakpoint, the piece that starts there).
    pub fn state(&self, k: usize, t: f64) -> PathState {
        self.state_in_piece(self.piece_in_action(k, t), t)
    }

    /// The motion at time `t` (s), in the piece that contains it (the later one at a
    /// breakpoint, see [`Self::piece_at`]).
    pub fn state_at(&self, t: f64) -> PathState {
        self.state_in_piece(self.piece_at(t), t)
    }

    /// The motion at time `t` (s) on piece `piece` (an index into [`Self::pieces`]), by that
    /// piece's own formula even a few ulps outside it.
    pub fn state_in_piece(&self, piece: usize, t: f64) -> PathState {
        let Piece {
            action: k, index, ..
        } = self.pieces[piece];
        self.pose_in_action(k, index, t - self.times[k])
    }

    fn pose_in_action(&self, k: usize, piece: usize, tau: f64) -> PathState {
        let action = &self.actions[k];
        let start = self.action_starts.get(k).copied().unwrap_or(self.start);
        let p = action.progress_in(piece, tau);
        match action.motion {
            Motion::Translate(d) => PathState {
                action: k,
                progress: p.s,
                pose: Pose {
                    position: start.position + d.into_inner() * p.s,
                    rotation: start.rotation,
                },
                twist: Twist {
                    linear: d.into_inner() * p.ds,
                    angular: Vector3::zeros(),
                },
                accel: Twist {
                    linear: d.into_inner() * p.dds,
                    angular: Vector3::zeros(),
                },
            },
            Motion::Rotate(axis) => {
                let pivot = start.transform_point(&self.pivot);
                let rot = UnitQuaternion::from_axis_angle(&axis, p.s);
                let position = pivot + rot * (start.position - pivot);
                let r = position - pivot;
                let k_vec = axis.into_inner();
                let omega = k_vec * p.ds;
                PathState {
                    action: k,
                    progress: p.s,
                    pose: Pose {
                        position,
                        rotation: rot * start.rotation,
                    },
                    twist: Twist {
                        linear: omega.cross(&r),
                        angular: omega,
                    },
                    accel: Twist {
                        linear: (k_vec * p.dds).cross(&r) + omega.cross(&omega.cross(&r)),
                        angular: k_vec * p.dds,
                    },
                }
            }
            Motion::Move {
                translation,
                rotation,
            } => {
                let pivot0 = start.transform_point(&self.pivot);
                let rot = UnitQuaternion::from_scaled_axis(rotation * p.s);
                let pivot = pivot0 + translation * p.s;
                let position = pivot + rot * (start.position - pivot0);
                let r = position - pivot;
                let omega = rotation * p.ds;
                PathState {
                    action: k,
                    progress: p.s,
                    pose: Pose {
                        position,
                        rotation: rot * start.rotation,
                    },
                    twist: Twist {
                        linear: translation * p.ds + omega.cross(&r),
                        angular: omega,
                    },
                    accel: Twist {
                        linear: translation * p.dds
                            + (rotation * p.dds).cross(&r)
                            + omega.cross(&omega.cross(&r)),
                        angular: rotation * p.dds,
                    },
                }
            }
        }
    }
}
