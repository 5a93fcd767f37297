//! Seeded random polygon worlds built on parry2d shapes: a walled arena
//! with randomly placed obstacles, convex (random convex hulls) and
//! non-convex (L-, T- and U-shaped unions of rectangles).
//!
//! The whole static world is one `parry2d::shape::Compound` of
//! `ConvexPolygon` parts (walls are `Segment` parts), which is what makes
//! ray casting fast. Things that move (pedestrians, pushable boxes; see
//! [`crate::physics`]) are kept beside it as a short list of outlines
//! ([`Mover`]) the physics rewrites after every step; rays are cast against
//! both, and a world without movers casts against the compound alone.

use crate::raycast::RayIndex;
use parry2d::math::{Pose, Vector};
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::{Ball, CompositeShapeRef, Compound, ConvexPolygon, Cuboid, SharedShape};
use rand::{RngExt, SeedableRng};
use serde::Serialize;

/// A generated world must place at least this fraction of the obstacles
/// asked for (rounded up), or the run fails with the count placed. Every
/// shipped scenario places all 28 of its obstacles at seeds 1 to 13.
pub const MIN_PLACED_FRACTION: f64 = 0.9;

/// Parameters of the world generator (checked: see [`WorldParams::check`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorldParams {
    /// Arena width and height, metres.
    pub arena: [f32; 2],
    /// Number of obstacles to place.
    pub obstacles: usize,
    /// Obstacle size range (diameter of the bounding circle), metres.
    pub size: [f32; 2],
    /// Minimum free space between obstacles, and between obstacles and
    /// walls, metres.
    pub min_free_space: f32,
    /// Fraction of obstacles that are non-convex.
    pub nonconvex_fraction: f32,
    /// Pedestrians: discs walking between random free-space waypoints.
    pub movers: usize,
    /// Pedestrian radius, metres.
    pub mover_radius: f32,
    /// Pedestrian walking speed, m/s.
    pub mover_speed: f32,
    /// Pushable boxes (dynamic bodies the robot can push).
    pub boxes: usize,
    /// Box side, metres.
    pub box_side: f32,
}

impl Default for WorldParams {
    /// A cluttered lab: a 10 m × 8 m room with 28 obstacles of 0.3–1.2 m.
    fn default() -> Self {
        WorldParams {
            arena: [10.0, 8.0],
            obstacles: 28,
            size: [0.3, 1.2],
            min_free_space: 0.6,
            nonconvex_fraction: 0.4,
            movers: 0,
            mover_radius: 0.2,
            mover_speed: 0.3,
            boxes: 0,
            box_side: 0.4,
        }
    }
}

/// The outline of something that moves, where it is now.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Mover {
    /// Centre, world coordinates.
    pub center: [f32; 2],
    /// Heading, radians.
    pub angle: f32,
    /// The outline.
    pub shape: MoverShape,
}

/// The outline of a [`Mover`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum MoverShape {
    /// A pedestrian: a disc of this radius.
    Disc(f32),
    /// A box with these half extents.
    Box([f32; 2]),
}

/// One obstacle: a union of convex polygons (world coordinates).
#[derive(Clone, Debug, Serialize)]
pub struct Obstacle {
    /// Convex parts, each a counter-clockwise list of vertices.
    pub parts: Vec<Vec<[f32; 2]>>,
    /// Whether the obstacle is non-convex.
    pub nonconvex: bool,
    /// Bounding circle centre.
    pub center: [f32; 2],
    /// Bounding circle radius.
    pub radius: f32,
}

/// A generated world.
#[derive(Clone)]
pub struct World {
    params: WorldParams,
    obstacles: Vec<Obstacle>,
    shape: Compound,
    /// For each compound part, the obstacle it belongs to (walls: `None`).
    part_owner: Vec<Option<usize>>,
    /// Where the movers are now (empty until the physics places them).
    movers: Vec<Mover>,
    /// Which parts a ray needs cast on ([`World::cast`]).
    index: RayIndex,
}

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub distance: f32,
    /// The obstacle hit, or `None` for an arena wall or a mover.
    pub obstacle: Option<usize>,
    /// The surface hit: walls 0–3, obstacle `i` is `4 + i`, mover `m` is
    /// `4 + obstacles + m`.
    pub surface: usize,
    /// The hit point, world coordinates.
    pub point: [f32; 2],
}

impl World {
    /// Generate a world from `params` and `seed`. The same seed gives the
    /// same world. Obstacles that cannot be placed after many tries are
    /// skipped; [`World::obstacles`] tells how many were placed.
    pub fn generate(params: &WorldParams, seed: u64) -> World {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let [w, h] = params.arena;
        let mut obstacles: Vec<Obstacle> = Vec::new();
        let mut tries = 0;
        while obstacles.len() < params.obstacles && tries < params.obstacles * 200 {
            tries += 1;
            let diameter = rng.random_range(params.size[0]..=params.size[1]);
            let radius = diameter / 2.0;
            let margin = radius + params.min_free_space;
            if 2.0 * margin >= w || 2.0 * margin >= h {
                continue;
            }
            let cx = rng.random_range(margin..w - margin);
            let cy = rng.random_range(margin..h - margin);
            if obstacles.iter().any(|o| {
                let dx = o.center[0] - cx;
                let dy = o.center[1] - cy;
                (dx * dx + dy * dy).sqrt() < o.radius + radius + params.min_free_space
            }) {
                continue;
            }
            let angle = rng.random_range(0.0..std::f32::consts::TAU);
            let nonconvex = rng.random_range(0.0..1.0f32) < params.nonconvex_fraction;
            let parts = if nonconvex {
                nonconvex_parts(&mut rng, radius)
            } else {
                vec![convex_part(&mut rng, radius)]
            };
            let (s, c) = angle.sin_cos();
            let parts = parts
                .into_iter()
                .map(|p| {
                    p.into_iter()
                        .map(|[x, y]| [cx + c * x - s * y, cy + s * x + c * y])
                        .collect()
                })
                .collect();
            obstacles.push(Obstacle {
                parts,
                nonconvex,
                center: [cx, cy],
                radius,
            });
        }
        Self::from_obstacles(params.clone(), obstacles)
    }

    /// Build a world from explicit obstacles (for tests and custom worlds).
    pub fn from_obstacles(params: WorldParams, obstacles: Vec<Obstacle>) -> World {
        let [w, h] = params.arena;
        let mut parts: Vec<(Pose, SharedShape)> = Vec::new();
        let mut part_owner = Vec::new();
        let corners = [
            Vector::new(0.0, 0.0),
            Vector::new(w, 0.0),
            Vector::new(w, h),
            Vector::new(0.0, h),
        ];
        for k in 0..4 {
            parts.push((
                Pose::identity(),
                SharedShape::segment(corners[k], corners[(k + 1) % 4]),
            ));
            part_owner.push(None);
        }
        for (i, o) in obstacles.iter().enumerate() {
            for p in &o.parts {
                let pts: Vec<Vector> = p.iter().map(|&[x, y]| Vector::new(x, y)).collect();
                if let Some(poly) = ConvexPolygon::from_convex_hull(&pts) {
                    parts.push((Pose::identity(), SharedShape::new(poly)));
                    part_owner.push(Some(i));
                }
            }
        }
        let shape = Compound::new(parts);
        World {
            params,
            obstacles,
            index: RayIndex::new(&shape),
            shape,
            part_owner,
            movers: Vec::new(),
        }
    }

    /// Where the movers are now.
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// Move the movers (the physics calls this after each step).
    pub fn set_movers(&mut self, movers: &[Mover]) {
        self.movers.clear();
        self.movers.extend_from_slice(movers);
    }

    /// The nearest mover a ray hits before `max_range`: its index and the
    /// hit.
    fn cast_movers(&self, ray: &Ray, max_range: f32) -> Option<(usize, f32)> {
        let mut best: Option<(usize, f32)> = None;
        for (m, mover) in self.movers.iter().enumerate() {
            let pose = Pose::new(Vector::new(mover.center[0], mover.center[1]), mover.angle);
            let limit = best.map_or(max_range, |(_, t)| t);
            let t = match mover.shape {
                MoverShape::Disc(r) => Ball::new(r).cast_ray(&pose, ray, limit, true),
                MoverShape::Box([hx, hy]) => {
                    Cuboid::new(Vector::new(hx, hy)).cast_ray(&pose, ray, limit, true)
                }
            };
            if let Some(t) = t {
                best = Some((m, t));
            }
        }
        best
    }

    /// The static world as one compound shape (walls and obstacle parts).
    #[cfg(test)]
    pub(crate) fn compound(&self) -> &Compound {
        &self.shape
    }

    /// The generator parameters.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    /// Number of distinct surfaces (4 walls, the obstacles, then the
    /// movers: pedestrians, then boxes).
    pub fn surfaces(&self) -> usize {
        4 + self.obstacles.len() + self.params.movers + self.params.boxes
    }

    /// The placed obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Obstacles placed and asked for (`params().obstacles`); a world
    /// places fewer when they do not fit (see [`World::generate`]).
    pub fn placed(&self) -> (usize, usize) {
        (self.obstacles.len(), self.params.obstacles)
    }

    /// The fewest obstacles a world asking for `requested` must place:
    /// [`MIN_PLACED_FRACTION`] of them, rounded up.
    pub fn min_placed(requested: usize) -> usize {
        (requested as f64 * MIN_PLACED_FRACTION).ceil() as usize
    }

    /// Whether enough obstacles were placed ([`World::min_placed`]).
    pub fn placed_enough(&self) -> bool {
        self.obstacles.len() >= Self::min_placed(self.params.obstacles)
    }

    /// Cast a ray from `origin` along the unit direction `dir`, up to
    /// `max_range`. `None` when nothing is hit.
    pub fn cast(&self, origin: [f32; 2], dir: [f32; 2], max_range: f32) -> Option<f32> {
        let ray = Ray::new(
            Vector::new(origin[0], origin[1]),
            Vector::new(dir[0], dir[1]),
        );
        let d = self.index.cast(&self.shape, &ray, max_range);
        if self.movers.is_empty() {
            return d;
        }
        match self.cast_movers(&ray, d.unwrap_or(max_range)) {
            Some((_, t)) => Some(t),
            None => d,
        }
    }

    /// Like [`World::cast`], also telling which obstacle was hit.
    pub fn cast_hit(&self, origin: [f32; 2], dir: [f32; 2], max_range: f32) -> Option<Hit> {
        let ray = Ray::new(
            Vector::new(origin[0], origin[1]),
            Vector::new(dir[0], dir[1]),
        );
        let stat =
            CompositeShapeRef(&self.shape).cast_local_ray_and_get_normal(&ray, max_range, true);
        let limit = stat.map_or(max_range, |(_, h)| h.time_of_impact);
        if let Some((m, t)) = self.cast_movers(&ray, limit) {
            return Some(Hit {
                distance: t,
                obstacle: None,
                surface: 4 + self.obstacles.len() + m,
                point: [origin[0] + dir[0] * t, origin[1] + dir[1] * t],
            });
        }
        let (part, hit) = stat?;
        Some(Hit {
            distance: hit.time_of_impact,
            obstacle: self.part_owner.get(part as usize).copied().flatten(),
            surface: match self.part_owner.get(part as usize).copied().flatten() {
                Some(i) => 4 + i,
                None => (part as usize).min(3),
            },
            point: [
                origin[0] + dir[0] * hit.time_of_impact,
                origin[1] + dir[1] * hit.time_of_impact,
            ],
        })
    }

    /// Signed clearance of a point: distance to the nearest obstacle or
    /// wall surface, negative inside an obstacle or outside the arena; and
    /// the nearest surface point.
    pub fn clearance(&self, p: [f32; 2]) -> (f32, [f32; 2]) {
        let [w, h] = self.params.arena;
        let inside_arena = p[0] > 0.0 && p[0] < w && p[1] > 0.0 && p[1] < h;
        let proj = self
            .shape
            .project_local_point(Vector::new(p[0], p[1]), false);
        let d = ((proj.point.x - p[0]).powi(2) + (proj.point.y - p[1]).powi(2)).sqrt();
        let signed = if proj.is_inside || !inside_arena {
            -d
        } else {
            d
        };
        (signed, [proj.point.x, proj.point.y])
    }

    /// A random point with at least `clearance` metres of free space around
    /// it, or `None` if none is found in many tries.
    pub fn free_point(&self, clearance: f32, seed: u64) -> Option<[f32; 2]> {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let [w, h] = self.params.arena;
        if 2.0 * clearance >= w || 2.0 * clearance >= h {
            return None;
        }
        // Prefer the most open of a few candidates: the robot starts well
        // inside free space rather than squeezed between obstacles.
        let mut best: Option<([f32; 2], f32)> = None;
        for _ in 0..2000 {
            let p = [
                rng.random_range(clearance..w - clearance),
                rng.random_range(clearance..h - clearance),
            ];
            let (c, _) = self.clearance(p);
            if c >= clearance && best.is_none_or(|(_, b)| c > b) {
                best = Some((p, c));
            }
        }
        best.map(|(p, _)| p)
    }
}

fn convex_part(rng: &mut impl RngExt, radius: f32) -> Vec<[f32; 2]> {
    let k = rng.random_range(3..=7usize);
    let mut angles: Vec<f32> = (0..k)
        .map(|_| rng.random_range(0.0..std::f32::consts::TAU))
        .collect();
    angles.sort_by(f32::total_cmp);
    let pts: Vec<[f32; 2]> = angles
        .iter()
        .map(|a| {
            let r = radius * rng.random_range(0.6..=1.0f32);
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    // A polygon with nearly collinear vertices is replaced by a square.
    let area: f32 = (0..k)
        .map(|i| {
            let [x0, y0] = pts[i];
            let [x1, y1] = pts[(i + 1) % k];
            x0 * y1 - x1 * y0
        })
        .sum::<f32>()
        / 2.0;
    if area < 0.3 * radius * radius {
        let s = radius * std::f32::consts::FRAC_1_SQRT_2;
        return vec![[-s, -s], [s, -s], [s, s], [-s, s]];
    }
    pts
}

fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> Vec<[f32; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

/// L, T or U shapes fitting in a circle of `radius`, as convex rectangles.
fn nonconvex_parts(rng: &mut impl RngExt, radius: f32) -> Vec<Vec<[f32; 2]>> {
    let s = radius * std::f32::consts::FRAC_1_SQRT_2; // half side of inscribed square
    let t = s * rng.random_range(0.3..0.5f32); // arm thickness
    match rng.random_range(0..3u8) {
        0 => vec![rect(-s, -s, s, -s + t), rect(-s, -s + t, -s + t, s)], // L
        1 => vec![rect(-s, s - t, s, s), rect(-t / 2.0, -s, t / 2.0, s - t)], // T
        _ => vec![
            rect(-s, -s, s, -s + t),
            rect(-s, -s + t, -s + t, s),
            rect(s - t, -s + t, s, s),
        ], // U
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_world() {
        let p = WorldParams::default();
        let a = World::generate(&p, 7);
        let b = World::generate(&p, 7);
        assert_eq!(
            serde_json::to_string(a.obstacles()).unwrap(),
            serde_json::to_string(b.obstacles()).unwrap()
        );
        let c = World::generate(&p, 8);
        assert_ne!(
            serde_json::to_string(a.obstacles()).unwrap(),
            serde_json::to_string(c.obstacles()).unwrap()
        );
    }

    #[test]
    fn default_world_is_cluttered_with_both_kinds() {
        let w = World::generate(&WorldParams::default(), 1);
        assert!(w.obstacles().len() >= 20, "{}", w.obstacles().len());
        assert!(w.obstacles().iter().any(|o| o.nonconvex));
        assert!(w.obstacles().iter().any(|o| !o.nonconvex));
    }

    #[test]
    fn ray_hits_wall_at_known_distance() {
        let p = WorldParams {
            arena: [10.0, 4.0],
            obstacles: 0,
            ..WorldParams::default()
        };
        let w = World::generate(&p, 0);
        let d = w.cast([2.0, 2.0], [1.0, 0.0], 20.0).unwrap();
        assert!((d - 8.0).abs() < 1e-5);
        assert_eq!(w.cast([2.0, 2.0], [1.0, 0.0], 5.0), None);
        let hit = w.cast_hit([2.0, 2.0], [0.0, 1.0], 20.0).unwrap();
        assert!((hit.distance - 2.0).abs() < 1e-5);
        assert_eq!(hit.obstacle, None);
    }

    #[test]
    fn ray_hits_square_obstacle() {
        let p = WorldParams {
            arena: [10.0, 10.0],
            obstacles: 0,
            ..WorldParams::default()
        };
        let o = Obstacle {
            parts: vec![rect(4.0, 4.0, 6.0, 6.0)],
            nonconvex: false,
            center: [5.0, 5.0],
            radius: 1.5,
        };
        let w = World::from_obstacles(p, vec![o]);
        let hit = w.cast_hit([1.0, 5.0], [1.0, 0.0], 20.0).unwrap();
        assert!((hit.distance - 3.0).abs() < 1e-5);
        assert_eq!(hit.obstacle, Some(0));
        let (c, _) = w.clearance([3.0, 5.0]);
        assert!((c - 1.0).abs() < 1e-5);
        let (c, _) = w.clearance([5.0, 5.0]);
        assert!(c < 0.0);
    }

    #[test]
    fn crowded_world_reports_what_it_placed() {
        let p = WorldParams {
            size: [5.0, 7.0],
            ..WorldParams::default()
        };
        let w = World::generate(&p, 1);
        let (placed, asked) = w.placed();
        assert_eq!(asked, 28);
        assert!(placed < World::min_placed(28), "{placed}");
        assert!(!w.placed_enough());
        assert!(World::generate(&WorldParams::default(), 1).placed_enough());
        assert_eq!(World::min_placed(28), 26);
        assert_eq!(World::min_placed(0), 0);
    }

    #[test]
    fn free_point_has_clearance() {
        let w = World::generate(&WorldParams::default(), 3);
        let p = w.free_point(0.5, 3).unwrap();
        assert!(w.clearance(p).0 >= 0.5);
    }
}
