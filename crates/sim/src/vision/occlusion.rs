//! What can hide the ball from a camera: the table top, the gantry's links and the paddle,
//! posed each world step; a line of sight is blocked when a parry ray cast from the camera
//! to the ball's centre hits one of them.
//!
//! The links have no colliders in rapier (nothing collides with them, `crate::gantry`);
//! their outlines are the boxes of [`crate::config::LinkConfig::occluder`], posed with the
//! links' rapier bodies. The net is a mesh and hides nothing.

use rapier3d::parry::query::{Ray, RayCast};
use rapier3d::parry::shape::{Cuboid, Cylinder};
use rapier3d::prelude::{Pose, Vector};

use pingpong_core::ball::Table;
use pingpong_core::math::Vec3;

use crate::config::GantryConfig;

use crate::gantry::Gantry;
use crate::paddle::to_glam;
use pingpong_core::robot::Axis;

/// Thickness of the table top, m.
const TABLE_THICKNESS_M: f64 = 0.025;

#[derive(Clone, Debug)]
enum Shape {
    Cuboid(Cuboid),
    Cylinder(Cylinder),
}

/// The occluders at one instant.
#[derive(Clone, Debug, Default)]
pub struct Occluders {
    items: Vec<(Pose, Shape)>,
}

impl Occluders {
    /// No occluders: every line of sight is clear.
    pub fn none() -> Self {
        Self::default()
    }

    /// The table top, the links' boxes and the paddle at the gantry's current pose.
    pub fn update(&mut self, table: &Table<f64>, gantry: &Gantry) {
        self.items.clear();
        let h = TABLE_THICKNESS_M / 2.0;
        self.items.push((
            Pose::from_translation(Vector::new(0.0, 0.0, -h as f32)),
            Shape::Cuboid(Cuboid::new(Vector::new(
                table.half_width_m as f32,
                table.half_length_m as f32,
                h as f32,
            ))),
        ));
        let cfg: &GantryConfig = gantry.config();
        for a in Axis::ALL {
            let b = &cfg.links[a.index()].occluder;
            if b.is_some() {
                let pose = gantry
                    .link_pose(a)
                    .prepend_translation(to_glam(&Vec3::from(b.centre_m)));
                let half = to_glam(&Vec3::from(b.half_extents_m));
                self.items.push((pose, Shape::Cuboid(Cuboid::new(half))));
            }
        }
        self.items.push((
            gantry.paddle_pose().pose,
            Shape::Cylinder(*gantry.paddle_shape()),
        ));
    }

    /// `true` when nothing lies on the segment from `from` to `to` (frame T).
    pub fn clear(&self, from: &Vec3<f64>, to: &Vec3<f64>) -> bool {
        let ray = Ray::new(to_glam(from), to_glam(&(to - from)));
        self.items.iter().all(|(pose, shape)| {
            let hit = match shape {
                Shape::Cuboid(s) => s.intersects_ray(pose, &ray, 1.0),
                Shape::Cylinder(s) => s.intersects_ray(pose, &ray, 1.0),
            };
            !hit
        })
    }
}
