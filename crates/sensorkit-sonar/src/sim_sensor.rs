//! The simulated sonar ring: a [`SimSensor`] that adds `sonar` records to simulated logs.

use crate::{SonarModel, SonarParams, SonarRing};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, SonarReading};
use sensorkit_sim::{SimSensor, World};

/// A ring of Polaroid-style sonars fired together, with the cone model of
/// [`SonarModel`] and Gaussian range noise; no echo is written as `null` (NaN in memory).
///
/// ```
/// use rand::SeedableRng;
/// use sensorkit::geometry::{Point2, Pose2};
/// use sensorkit::log::Record;
/// use sensorkit::sim::{Polygon, SimSensor, World};
/// use sensorkit::sonar::{SonarParams, SonarRing, SonarSensor};
///
/// let room = Polygon::room(
///     vec![Point2::new(-2.0, -2.0), Point2::new(3.0, -2.0), Point2::new(3.0, 2.0), Point2::new(-2.0, 2.0)],
///     None,
/// );
/// let world = World { polygons: vec![room], landmarks: vec![], ceiling_height: None };
/// let sonar = SonarSensor::new(SonarRing::ring24(0.25), SonarParams::default());
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let Some(Record::Sonar { readings, .. }) = sonar.observe(&world, &Pose2::identity(), 0.0, &mut rng) else { panic!() };
/// assert_eq!(readings.len(), 24);
/// // Sensor 0 looks at the east wall, 3 m from the centre, 2.75 m from the sensor.
/// assert!((readings[0].range - 2.75).abs() < 0.05);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SonarSensor {
    /// The mounting poses.
    pub ring: SonarRing,
    /// Beam, limits and noise of every sensor of the ring.
    pub params: SonarParams,
    /// Time between two firings of the ring (s). Default 0.5 (a Pioneer ring fires at 2 Hz).
    pub period_s: f64,
}

impl SonarSensor {
    /// A ring fired every 0.5 s.
    pub fn new(ring: SonarRing, params: SonarParams) -> Self {
        SonarSensor { ring, params, period_s: 0.5 }
    }
}

impl SimSensor for SonarSensor {
    fn name(&self) -> &str {
        "sonar"
    }

    fn period(&self) -> f64 {
        self.period_s
    }

    /// `None` when the parameters or the ring are invalid.
    fn observe(&self, world: &World, world_from_robot: &Pose2, _t: f64, rng: &mut ChaCha8Rng) -> Option<Record> {
        self.ring.validate().ok()?;
        let model = SonarModel::new(world, self.params).ok()?;
        let noise = Normal::new(0.0, self.params.range_sigma).ok()?;
        let readings = self
            .ring
            .robot_from_sonar
            .iter()
            .map(|mount| {
                let range = match model.echo(&world_from_robot.compose(mount)) {
                    Some(e) => {
                        let r = e.range + noise.sample(rng);
                        if self.params.is_echo(r) {
                            r
                        } else {
                            f64::NAN
                        }
                    }
                    None => f64::NAN,
                };
                SonarReading { sensor_pose: *mount, range }
            })
            .collect();
        Some(Record::Sonar {
            beam_width: self.params.beam_width,
            range_max: self.params.range_max,
            readings,
            range_min: Some(self.params.range_min),
            range_sigma: Some(self.params.range_sigma),
        })
    }
}
