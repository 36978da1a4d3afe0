//! Specimen protection in the controller, on the same sample as the law: limits derived from
//! the test itself, each of which unloads the specimen to the preload and holds it there
//! (docs/cli.md, protection). A limit checked by the master after each coupled step comes a
//! step late and cannot unload: at 0.2 Hz a collapsing estimate took the force from 5 kN to
//! -8.9 kN in 5 ms.
//!
//! The limits, for a cycle with desired peak P and valley V (range R = P - V):
//! * the force above P + `force_limit_fraction` R, or below V - `force_limit_fraction` R;
//! * compression on a tension-only test (V >= 0, as every C(T) test): the force below
//!   -`COMPRESSION_FRACTION` R;
//! * the command at its limit u_max without a break for `saturation_trip_s`.

use serde::{Deserialize, Serialize};

/// A tension-only test trips at this fraction of the range below zero force (120 N in the
/// paper's test): the load cell's offset and noise stay well inside it.
pub const COMPRESSION_FRACTION: f64 = 0.02;

/// The unload's duration, s: from the force commanded at the trip to the preload along a
/// half cosine (from the commanded force, not the measured one, so that the law reverses a
/// runaway at once: its error is the whole excursion).
pub const UNLOAD_S: f64 = 0.5;

/// What tripped, as the `interlock` output codes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Trip {
    ForceAbove = 1,
    ForceBelow = 2,
    Compression = 3,
    CommandPinned = 4,
    PressureLost = 5,
}

impl Trip {
    pub fn code(self) -> i32 {
        self as i32
    }

    pub fn describe(self) -> &'static str {
        match self {
            Trip::ForceAbove => {
                "force above the desired peak by more than force_limit_fraction of the range"
            }
            Trip::ForceBelow => {
                "force below the desired valley by more than force_limit_fraction of the range"
            }
            Trip::Compression => "compression on a tension-only test (desired valley >= 0)",
            Trip::CommandPinned => "command at u_max for saturation_trip_s without a break",
            Trip::PressureLost => {
                "vessel pressure below its highest by more than pressure_loss_fraction"
            }
        }
    }
}

/// The limits' settings, from the controller's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Beyond the desired peak or valley, as a fraction of the range (0 = off).
    pub force_limit_fraction: f64,
    /// The command at u_max this long trips, s (0 = off).
    pub saturation_trip_s: f64,
    pub u_max_v: f64,
    /// The force the unload goes to, N.
    pub preload_n: f64,
    /// The vessel pressure falling this fraction below the highest it reached trips, once
    /// that was at least [`PRESSURE_WATCH_MIN_PA`] (0 = off).
    pub pressure_loss_fraction: f64,
}

/// The vessel pressure from which its loss is watched, Pa: below it there is no test
/// pressure to lose (and a transducer's zero drifts).
pub const PRESSURE_WATCH_MIN_PA: f64 = 1e6;

/// The trip, once it happened: what, when, from which force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tripped {
    pub trip: Trip,
    pub at_s: f64,
    /// The measured force at the trip, N.
    pub force_n: f64,
    /// The force the law commanded then, where the unload starts, N.
    pub command_n: f64,
    /// The limit crossed, N (the command limit, V, for a pinned command; the pressure, Pa,
    /// for a lost one).
    pub limit: f64,
}

/// What one evaluation of the limits found (see [`Protection::assess`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Assessment {
    pub tripped: Option<Tripped>,
    pinned_since_s: Option<f64>,
    pressure_peak_pa: f64,
}

/// The limits' state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Protection {
    settings: Settings,
    /// Since when the command has sat at its limit, s.
    pinned_since_s: Option<f64>,
    /// The highest vessel pressure so far, Pa.
    pressure_peak_pa: f64,
    tripped: Option<Tripped>,
    /// Whether the trip has been logged (saved with the state: a restored trip is not
    /// logged again).
    reported: bool,
}

impl Protection {
    pub fn new(settings: Settings) -> Self {
        Self {
            settings,
            pinned_since_s: None,
            pressure_peak_pa: 0.0,
            tripped: None,
            reported: false,
        }
    }

    pub fn tripped(&self) -> Option<Tripped> {
        self.tripped
    }

    /// The trip to log, once.
    pub fn take_report(&mut self) -> Option<Tripped> {
        let new = self.tripped.filter(|_| !self.reported);
        self.reported |= new.is_some();
        new
    }

    /// The limit `y` crosses at `t_s` in a cycle of desired `peak` and `valley`, if any.
    fn crossed(&self, y: f64, peak: f64, valley: f64) -> Option<(Trip, f64)> {
        let range = peak - valley;
        let f = self.settings.force_limit_fraction;
        if f > 0.0 && range > 0.0 {
            let above = peak + f * range;
            if y > above {
                return Some((Trip::ForceAbove, above));
            }
            let below = valley - f * range;
            let compression = -COMPRESSION_FRACTION * range;
            if valley >= 0.0 && y < compression {
                return Some((Trip::Compression, compression));
            }
            if y < below {
                return Some((Trip::ForceBelow, below));
            }
        }
        None
    }

    /// What the force sample `y` and the command `u` the law computed for it at `t_s`, when
    /// it commanded the force `command_n`, make of the limits: the trip (the one already
    /// latched, or one these values cause) and since when the command has been pinned.
    /// Changes nothing: the outputs may be evaluated more than once at an instant (after a
    /// set, before a step); [`Protection::commit`] latches the assessment of the sample the
    /// step takes.
    pub fn assess(
        &self,
        t_s: f64,
        (y, command_n): (f64, f64),
        u: f64,
        (peak, valley): (f64, f64),
        p_vessel_pa: f64,
    ) -> Assessment {
        let pressure_peak_pa = self.pressure_peak_pa.max(p_vessel_pa);
        if self.tripped.is_some() {
            return Assessment {
                tripped: self.tripped,
                pinned_since_s: self.pinned_since_s,
                pressure_peak_pa,
            };
        }
        let trip = |trip, limit| {
            Some(Tripped {
                trip,
                at_s: t_s,
                force_n: y,
                command_n,
                limit,
            })
        };
        if let Some((what, limit)) = self
            .crossed(y, peak, valley)
            .or_else(|| self.pressure_lost(p_vessel_pa, pressure_peak_pa))
        {
            return Assessment {
                tripped: trip(what, limit),
                pinned_since_s: self.pinned_since_s,
                pressure_peak_pa,
            };
        }
        let s = self.settings;
        let pinned = s.saturation_trip_s > 0.0 && u.abs() >= s.u_max_v;
        let pinned_since_s = if pinned {
            Some(self.pinned_since_s.unwrap_or(t_s))
        } else {
            None
        };
        let tripped = match pinned_since_s {
            Some(since) if t_s - since >= s.saturation_trip_s => {
                trip(Trip::CommandPinned, s.u_max_v)
            }
            _ => None,
        };
        Assessment {
            tripped,
            pinned_since_s,
            pressure_peak_pa,
        }
    }

    /// The pressure-loss limit, where `p_pa` has fallen below it (`peak_pa` the highest).
    fn pressure_lost(&self, p_pa: f64, peak_pa: f64) -> Option<(Trip, f64)> {
        let f = self.settings.pressure_loss_fraction;
        let limit = (1.0 - f) * peak_pa;
        (f > 0.0 && peak_pa >= PRESSURE_WATCH_MIN_PA && p_pa < limit)
            .then_some((Trip::PressureLost, limit))
    }

    /// Latch an assessment: the sample it was made of is the one the step takes.
    pub fn commit(&mut self, assessment: Assessment) {
        if self.tripped.is_none() {
            self.tripped = assessment.tripped;
            self.pinned_since_s = assessment.pinned_since_s;
        }
        self.pressure_peak_pa = assessment.pressure_peak_pa;
    }

    /// Assess and latch at once (the unit tests' shorthand for an evaluation and its step).
    #[cfg(test)]
    fn check(&mut self, t_s: f64, sample: (f64, f64), u: f64, peak: f64, valley: f64) {
        let a = self.assess(t_s, sample, u, (peak, valley), 0.0);
        self.commit(a);
    }

    /// The unload's force and rate at `t_s` after a trip: a half cosine from the force at
    /// the trip to the preload over [`UNLOAD_S`], then the preload.
    pub fn unload_reference(&self, trip: Option<Tripped>, t_s: f64) -> Option<(f64, f64)> {
        let t = trip?;
        let s = ((t_s - t.at_s) / UNLOAD_S).clamp(0.0, 1.0);
        let swing = self.settings.preload_n - t.command_n;
        let w = std::f64::consts::PI / UNLOAD_S;
        let force = t.command_n + swing * 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
        let rate = if s < 1.0 {
            swing * 0.5 * w * (std::f64::consts::PI * s).sin()
        } else {
            0.0
        };
        Some((force, rate))
    }

    /// Whether the unload has reached the preload (the master may stop).
    pub fn unloaded(trip: Option<Tripped>, t_s: f64) -> bool {
        trip.is_some_and(|t| t_s - t.at_s >= UNLOAD_S)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn protection(fraction: f64, pinned_s: f64) -> Protection {
        Protection::new(Settings {
            force_limit_fraction: fraction,
            saturation_trip_s: pinned_s,
            u_max_v: 10.0,
            preload_n: 5000.0,
            pressure_loss_fraction: 0.05,
        })
    }

    #[test]
    fn a_vessel_losing_pressure_trips_once_it_held_one() {
        // Pressurized to 30 MPa: 28.6 MPa (4.7 % down) holds, 28.4 MPa (5.3 %) trips at
        // 95 % of the highest, 28.5 MPa.
        let mut p = protection(0.5, 0.0);
        for (t, pressure) in [(1.0, 10e6), (2.0, 30e6), (3.0, 28.6e6)] {
            let a = p.assess(t, (5000.0, 5000.0), 0.0, (8000.0, 2000.0), pressure);
            p.commit(a);
            assert!(p.tripped().is_none(), "{pressure} Pa");
        }
        let a = p.assess(4.0, (5000.0, 5000.0), 0.0, (8000.0, 2000.0), 28.4e6);
        p.commit(a);
        let t = p.tripped().unwrap();
        assert_eq!(t.trip, Trip::PressureLost);
        assert!((t.limit - 28.5e6).abs() < 1e-6);
        // Below 1 MPa there is no test pressure to lose: 0.9 MPa falling to 0 does not trip.
        let mut q = protection(0.5, 0.0);
        for pressure in [0.9e6, 0.0] {
            let a = q.assess(1.0, (5000.0, 5000.0), 0.0, (8000.0, 2000.0), pressure);
            q.commit(a);
        }
        assert!(q.tripped().is_none());
    }

    #[test]
    fn each_limit_trips_where_the_test_puts_it() {
        // The paper's test: peak 8 kN, valley 2 kN, range 6 kN; fraction 0.5.
        let cases = [
            (11_001.0, Some(Trip::ForceAbove)),
            (10_999.0, None),
            (-121.0, Some(Trip::Compression)),
            (-119.0, None),
        ];
        for (y, want) in cases {
            let mut p = protection(0.5, 0.0);
            p.check(1.0, (y, 5000.0), 0.0, 8000.0, 2000.0);
            assert_eq!(p.tripped().map(|t| t.trip), want, "y = {y}");
        }
        // A tension-compression test (valley -2 kN): no compression limit, the valley's.
        let mut p = protection(0.5, 0.0);
        p.check(1.0, (-4000.0, 0.0), 0.0, 2000.0, -2000.0);
        assert!(p.tripped().is_none());
        p.check(1.0, (-4001.0, 0.0), 0.0, 2000.0, -2000.0);
        let t = p.tripped().unwrap();
        assert_eq!((t.trip, t.limit), (Trip::ForceBelow, -4000.0));
    }

    #[test]
    fn a_pinned_command_trips_after_its_time_and_a_break_restarts_the_count() {
        let mut p = protection(0.0, 0.25);
        let at = |n: u32| f64::from(n) * 1e-3;
        // 0.2 s at +u_max, a break, then -u_max from 0.201 s.
        for n in 0..200 {
            p.check(at(n), (5000.0, 5000.0), 10.0, 8000.0, 2000.0);
        }
        p.check(at(200), (5000.0, 5000.0), 9.9, 8000.0, 2000.0);
        for n in 201..451 {
            p.check(at(n), (5000.0, 5000.0), -10.0, 8000.0, 2000.0);
        }
        assert!(p.tripped().is_none(), "0.249 s pinned");
        p.check(at(451), (5000.0, 5000.0), -10.0, 8000.0, 2000.0);
        let t = p.tripped().unwrap();
        assert_eq!((t.trip, t.at_s), (Trip::CommandPinned, at(451)));
    }

    #[test]
    fn the_unload_goes_from_the_trip_to_the_preload_continuously() {
        // Tripped at 11.5 kN measured while the law commanded 7.5 kN: the unload starts there.
        let mut p = protection(0.5, 0.0);
        p.check(2.0, (11_500.0, 7500.0), 0.0, 8000.0, 2000.0);
        let trip = p.tripped();
        assert_eq!(p.unload_reference(trip, 2.0), Some((7500.0, 0.0)));
        let (mid, rate) = p.unload_reference(trip, 2.25).unwrap();
        assert!((mid - 6250.0).abs() < 1e-9, "{mid}");
        // The half cosine's peak rate: swing pi / (2 T).
        assert!((rate + 2500.0 * std::f64::consts::PI / (2.0 * UNLOAD_S)).abs() < 1e-9);
        assert_eq!(p.unload_reference(trip, 3.0), Some((5000.0, 0.0)));
        assert!(!Protection::unloaded(trip, 2.49) && Protection::unloaded(trip, 2.5));
        assert!(p.take_report().is_some() && p.take_report().is_none());
    }
}
