//! The detector model: how likely the hand camera's object detector is to miss an item in view,
//! to report one that is not there, and to give it a similar class's label.
//!
//! The same model does two jobs. The simulator draws its detections from it (seeded), and the
//! search reads it from [`crate::RobotSpec::detector`] to judge a look: how likely a planned
//! view was to miss a target standing in it, so that a poor look can be looked at again and a
//! belief can be updated by the miss probability of the views actually taken. A real robot's
//! spec carries its own detector's figures (measured on its own data); the model is a datasheet,
//! not the ground truth of an episode.
//!
//! # The miss probability
//!
//! A visible item at distance `d`, seen at incidence `theta` to the surface it rests on (the
//! angle between the camera ray and the surface's normal, 0 head-on), with a share `o` of its
//! sample points hidden or out of the frame, is missed with probability
//!
//! ```text
//! P(miss) = 1 - (1 - m0) (1 - m_d d) (1 - m_g g(theta)) (1 - m_o o),
//! g(theta) = clamp((theta - 60 deg) / 30 deg, 0, 1),
//! ```
//!
//! each factor clamped to `[0, 1]`: independent causes of a miss, so the result stays a
//! probability whatever the parameters. `g` is zero up to 60 degrees (a detector trained on
//! photographs taken at every angle loses little until the view grazes the surface).
//!
//! # False detections and confusions
//!
//! Each view reports a Poisson number of false detections with mean
//! [`DetectorModel::false_per_view`] (placed on a carrier in view, labelled from items plausible
//! there: the simulator's choice), and each true detection carries a similar class's label with
//! probability [`DetectorModel::confusion_probability`]. Draws are independent per view: a
//! confusion that a detector makes of one object from every pose is not modelled (no second
//! view could catch it, and no figure tells us how often it happens).
//!
//! # The presets
//!
//! `none` is the perfect detector every figure before was measured with. `realistic` and
//! `harsh` are documented assumptions, not measurements of one detector: open-vocabulary
//! detectors' published scores are average precisions over whole images, and no figure we could
//! find splits recall by distance or viewing angle. What they rest on is COCO's split by object
//! size: detectors recall small objects (under 32 x 32 pixels) far worse than medium and large
//! ones, and a 0.1 m item is a medium object for the hand camera (640 pixels over 60 degrees) at
//! 0.6 m and a small one at 2 m. `realistic` misses 8% of items seen head-on at 0.6 m and 16% at
//! 2 m; `harsh` 21% and 35%, with one false detection every five views.
//! See `docs/noise.md`.

use serde::{Deserialize, Serialize};

/// Angle of incidence to the resting surface below which the view does not add to the miss.
pub const GRAZING_FROM_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// The detector's error model (all zero: a perfect detector).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorModel {
    /// Probability of missing a fully visible item seen head-on at no distance, `m0`.
    pub miss_probability: f64,
    /// Miss probability added per metre of distance, `m_d` (per metre, in `[0, 1]`).
    pub miss_per_m: f64,
    /// Miss probability of a grazing view (incidence 90 degrees), `m_g`: the view's share rises
    /// linearly from 60 degrees.
    pub miss_grazing: f64,
    /// Miss probability of an item hidden entirely, `m_o`, scaled by the hidden share.
    pub miss_occluded: f64,
    /// Mean number of false detections per view.
    pub false_per_view: f64,
    /// Probability that a detection carries a similar class's label.
    pub confusion_probability: f64,
    /// Standard deviation of the reported position along each axis, metres.
    pub position_sigma_m: f64,
}

/// The named presets of `--noise`.
pub const PRESETS: [&str; 3] = ["none", "realistic", "harsh"];

impl DetectorModel {
    /// The preset called `name` (`none`, `realistic`, `harsh`), or an error naming the choices.
    pub fn preset(name: &str) -> Result<DetectorModel, String> {
        match name.trim() {
            "none" => Ok(DetectorModel::default()),
            "realistic" => Ok(DetectorModel {
                miss_probability: 0.05,
                miss_per_m: 0.06,
                miss_grazing: 0.25,
                miss_occluded: 0.6,
                false_per_view: 0.05,
                confusion_probability: 0.05,
                position_sigma_m: 0.02,
            }),
            "harsh" => Ok(DetectorModel {
                miss_probability: 0.15,
                miss_per_m: 0.12,
                miss_grazing: 0.5,
                miss_occluded: 0.9,
                false_per_view: 0.2,
                confusion_probability: 0.15,
                position_sigma_m: 0.05,
            }),
            other => Err(format!(
                "`{other}` is not a detector preset\n  fix: use one of {}",
                PRESETS.join(", ")
            )),
        }
    }

    /// Whether the detector is perfect (every rate zero).
    pub fn is_perfect(&self) -> bool {
        *self == DetectorModel::default()
    }

    /// Checks every parameter: probabilities in `[0, 1]`, the false-detection mean in `[0, 20]`,
    /// the position noise in `[0, 1]` metres. The error names the key and its range.
    pub fn validate(&self) -> Result<(), String> {
        let unit = [
            ("miss_probability", self.miss_probability),
            ("miss_per_m", self.miss_per_m),
            ("miss_grazing", self.miss_grazing),
            ("miss_occluded", self.miss_occluded),
            ("confusion_probability", self.confusion_probability),
        ];
        for (key, v) in unit {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(format!(
                    "detector.{key}: {v} is not a probability\n  fix: give a number in [0, 1]"
                ));
            }
        }
        if !(self.false_per_view.is_finite() && (0.0..=20.0).contains(&self.false_per_view)) {
            return Err(format!(
                "detector.false_per_view: {} is not a mean count of false detections per view\n  fix: give a number in [0, 20]",
                self.false_per_view
            ));
        }
        if !(self.position_sigma_m.is_finite() && (0.0..=1.0).contains(&self.position_sigma_m)) {
            return Err(format!(
                "detector.position_sigma_m: {} is not a distance in metres\n  fix: give a number in [0, 1] (metres, not negative)",
                self.position_sigma_m
            ));
        }
        Ok(())
    }

    /// Probability of missing an item in view at `distance_m`, at `incidence_rad` to its resting
    /// surface, with `hidden_share` of it hidden or out of the frame (see the module docs).
    /// Inputs out of range are clamped; a non-finite one counts as the worst case.
    pub fn miss(&self, distance_m: f64, incidence_rad: f64, hidden_share: f64) -> f64 {
        let c = |v: f64| if v.is_finite() { v.clamp(0.0, 1.0) } else { 1.0 };
        let d = if distance_m.is_finite() { distance_m.max(0.0) } else { f64::INFINITY };
        let g = if incidence_rad.is_finite() {
            ((incidence_rad.abs() - GRAZING_FROM_RAD)
                / (std::f64::consts::FRAC_PI_2 - GRAZING_FROM_RAD))
                .clamp(0.0, 1.0)
        } else {
            1.0
        };
        let seen = (1.0 - c(self.miss_probability))
            * (1.0 - c(self.miss_per_m * d))
            * (1.0 - c(self.miss_grazing * g))
            * (1.0 - c(self.miss_occluded * c(hidden_share)));
        (1.0 - seen).clamp(0.0, 1.0)
    }
}

/// The angle between the ray from `eye` to `p` and the vertical (the normal of the horizontal
/// surfaces items rest on), radians in `[0, pi/2]`.
pub fn incidence_to_horizontal(eye: [f64; 3], p: [f64; 3]) -> f64 {
    let (dx, dy, dz) = (p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]);
    let n = (dx * dx + dy * dy + dz * dz).sqrt();
    if n < 1e-9 {
        return 0.0;
    }
    (dz.abs() / n).clamp(0.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_perfect_detector_never_misses() {
        let d = DetectorModel::preset("none").unwrap();
        assert!(d.is_perfect());
        assert_eq!(d.miss(2.9, 1.5, 0.9), 0.0);
    }

    #[test]
    fn misses_rise_with_distance_grazing_and_occlusion_and_stay_probabilities() {
        for name in ["realistic", "harsh"] {
            let d = DetectorModel::preset(name).unwrap();
            d.validate().unwrap();
            assert!(d.miss(2.0, 0.0, 0.0) > d.miss(0.5, 0.0, 0.0));
            assert!(d.miss(0.5, 1.5, 0.0) > d.miss(0.5, 0.5, 0.0));
            assert_eq!(
                d.miss(0.5, 0.5, 0.0),
                d.miss(0.5, 1.0, 0.0),
                "no grazing term below 60 deg"
            );
            assert!(d.miss(0.5, 0.0, 0.8) > d.miss(0.5, 0.0, 0.1));
            for x in [
                d.miss(1e9, 9.0, 7.0),
                d.miss(f64::NAN, f64::NAN, f64::NAN),
                d.miss(-3.0, -1.0, -1.0),
            ] {
                assert!((0.0..=1.0).contains(&x), "{x}");
            }
        }
        let (r, h) =
            (DetectorModel::preset("realistic").unwrap(), DetectorModel::preset("harsh").unwrap());
        assert!(h.miss(1.0, 0.3, 0.2) > r.miss(1.0, 0.3, 0.2));
    }

    #[test]
    fn bad_parameters_are_refused_by_name_and_range() {
        let e = DetectorModel::preset("noisy").unwrap_err();
        assert!(e.contains("noisy") && e.contains("realistic"), "{e}");
        let mut d = DetectorModel::preset("realistic").unwrap();
        d.miss_per_m = 1.5;
        let e = d.validate().unwrap_err();
        assert!(e.contains("detector.miss_per_m") && e.contains("[0, 1]"), "{e}");
        d.miss_per_m = 0.1;
        d.position_sigma_m = -0.1;
        assert!(d.validate().unwrap_err().contains("position_sigma_m"));
        d.position_sigma_m = 0.0;
        d.false_per_view = f64::NAN;
        assert!(d.validate().unwrap_err().contains("false_per_view"));
    }

    #[test]
    fn incidence_is_measured_from_the_vertical() {
        assert!(incidence_to_horizontal([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]).abs() < 1e-12);
        let side = incidence_to_horizontal([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert!((side - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }
}
