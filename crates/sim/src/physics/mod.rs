//! The world's physics on rapier2d: walls and obstacles are fixed
//! colliders, the robot and the pedestrians are kinematic bodies, pushable
//! boxes are dynamic bodies.
//!
//! **The robot is a kinematic position-based body driven by its
//! kinematics** (not rapier's `KinematicCharacterController`, whose
//! gravity, ground and slope rules assume a side view and make a top-down
//! robot slide differently on walls facing "up"). Each integration step
//! the robot's kinematics give the desired translation; the disc is
//! shape-cast along it through rapier's query pipeline (walls, obstacles,
//! pedestrians); at a hit it stops at a small gap ([`SKIN`]) and the rest
//! of the motion slides along the surface (its part into the surface
//! removed), up to [`SLIDE_ITERATIONS`] times; the heading always follows
//! the kinematics. Boxes are left out of the robot's cast: the robot's
//! kinematic body pushes them through rapier's contact solver. A step
//! is a *contact* when the robot's cast hit something, a pedestrian's cast
//! hit the robot, or the narrow phase reports an active contact of the
//! robot's collider (a box, after the engine's step).
//!
//! Rapier's query pipeline is built by the broad phase and is empty until
//! the first `step()`: [`Physics::new`] steps once before any query.
//!
//! Determinism: one simulator runs on one thread (rapier without its
//! `parallel` feature), so the same seed gives the same frames whatever the
//! number of threads running simulators side by side.

mod pedestrian;

use crate::dynamics::Pose;
use crate::sensor::SimRng;
use crate::world::{Mover, MoverShape, World};
use pedestrian::Pedestrian;
use rand::SeedableRng;
use rapier2d::parry::query::ShapeCastOptions;
use rapier2d::prelude::*;
/// The engine's rigid pose (the robot's [`Pose`] is ours).
type Isometry = rapier2d::math::Pose;

/// The gap kept between a moving disc and what it hits, metres.
pub const SKIN: f32 = 0.002;
/// Most slides along surfaces in one step.
pub const SLIDE_ITERATIONS: usize = 4;
/// Linear and angular damping of boxes (floor friction), 1/s.
pub const BOX_DAMPING: f32 = 4.0;

/// The physics of one simulation.
pub struct Physics {
    pw: PhysicsWorld,
    robot: RigidBodyHandle,
    robot_collider: ColliderHandle,
    robot_radius: f32,
    pedestrians: Vec<Pedestrian>,
    boxes: Vec<(RigidBodyHandle, [f32; 2])>,
    rng: SimRng,
    outlines: Vec<Mover>,
    arena: [f32; 2],
}

/// Where a cast disc ended and what it hit.
struct Slide {
    to: Vector,
    hit: Option<ColliderHandle>,
}

impl Physics {
    /// The physics of `world` with a robot disc of `radius` at `start`;
    /// pedestrians and boxes (`world.params()`) are placed at random free
    /// points from `seed`, away from the robot. Positions that find no
    /// free room are skipped.
    pub fn new(world: &World, radius: f32, start: &Pose, seed: u64) -> Physics {
        let mut pw = PhysicsWorld::new();
        pw.gravity = Vector::ZERO;
        add_static(&mut pw, world);
        let (robot, robot_collider) = pw.insert(
            RigidBodyBuilder::kinematic_position_based()
                .translation(Vector::new(start.x as f32, start.y as f32)),
            ColliderBuilder::ball(radius).active_collision_types(ActiveCollisionTypes::all()),
        );
        let mut p = Physics {
            pw,
            robot,
            robot_collider,
            robot_radius: radius,
            pedestrians: Vec::new(),
            boxes: Vec::new(),
            rng: SimRng::seed_from_u64(seed),
            outlines: Vec::new(),
            arena: world.params().arena,
        };
        p.place_movers(world, start);
        p.pw.step();
        p.write_outlines();
        p
    }

    fn place_movers(&mut self, world: &World, start: &Pose) {
        let params = world.params().clone();
        let robot = [start.x as f32, start.y as f32];
        let mut taken: Vec<([f32; 2], f32)> = vec![(robot, self.robot_radius + 0.5)];
        for _ in 0..params.movers {
            let r = params.mover_radius;
            if let Some(c) = free_spot(world, &mut self.rng, r + 0.05, &taken) {
                taken.push((c, r + 0.05));
                let (body, _) = self.pw.insert(
                    RigidBodyBuilder::kinematic_position_based()
                        .translation(Vector::new(c[0], c[1])),
                    ColliderBuilder::ball(r).active_collision_types(ActiveCollisionTypes::all()),
                );
                self.pedestrians
                    .push(Pedestrian::new(body, r, params.mover_speed));
            }
        }
        for _ in 0..params.boxes {
            let h = params.box_side / 2.0;
            let reach = h * std::f32::consts::SQRT_2;
            if let Some(c) = free_spot(world, &mut self.rng, reach + 0.05, &taken) {
                taken.push((c, reach + 0.05));
                let (body, _) = self.pw.insert(
                    RigidBodyBuilder::dynamic()
                        .translation(Vector::new(c[0], c[1]))
                        .linear_damping(BOX_DAMPING)
                        .angular_damping(BOX_DAMPING),
                    ColliderBuilder::cuboid(h, h),
                );
                self.boxes.push((body, [h, h]));
            }
        }
    }

    /// Pedestrians placed.
    pub fn pedestrians(&self) -> usize {
        self.pedestrians.len()
    }

    /// Boxes placed.
    pub fn boxes(&self) -> usize {
        self.boxes.len()
    }

    /// Where the movers are now: pedestrians, then boxes.
    pub fn outlines(&self) -> &[Mover] {
        &self.outlines
    }

    fn write_outlines(&mut self) {
        self.outlines.clear();
        for p in &self.pedestrians {
            let t = self.pw.bodies[p.body].translation();
            self.outlines.push(Mover {
                center: [t.x, t.y],
                angle: 0.0,
                shape: MoverShape::Disc(p.radius),
            });
        }
        for (b, half) in &self.boxes {
            let body = &self.pw.bodies[*b];
            let t = body.translation();
            self.outlines.push(Mover {
                center: [t.x, t.y],
                angle: body.rotation().angle(),
                shape: MoverShape::Box(*half),
            });
        }
    }

    /// Whether anything moves (pedestrians or boxes).
    pub fn has_movers(&self) -> bool {
        !self.pedestrians.is_empty() || !self.boxes.is_empty()
    }

    /// Put the robot at `pose` at once (no collision check).
    pub fn place(&mut self, pose: &Pose) {
        let v = Vector::new(pose.x as f32, pose.y as f32);
        let body = &mut self.pw.bodies[self.robot];
        body.set_translation(v, true);
        body.set_next_kinematic_translation(v);
    }

    /// One integration step of `dt` seconds: the robot moves from `from`
    /// towards `to` (sliding or stopping on contact), the pedestrians walk,
    /// the engine steps. The pose reached and whether the robot touched
    /// anything.
    pub fn step(&mut self, from: &Pose, to: &Pose, dt: f32) -> (Pose, bool) {
        let start = Vector::new(from.x as f32, from.y as f32);
        let want = Vector::new((to.x - from.x) as f32, (to.y - from.y) as f32);
        let filter = QueryFilter::exclude_dynamic().exclude_rigid_body(self.robot);
        let s = slide(&self.pw, filter, self.robot_radius, start, want);
        let reached = match s.hit {
            None => *to,
            Some(_) => Pose {
                x: s.to.x as f64,
                y: s.to.y as f64,
                theta: to.theta,
            },
        };
        let mut contact = s.hit.is_some();
        self.pw.bodies[self.robot].set_next_kinematic_translation(s.to);
        if self.has_movers() {
            contact |= self.walk(dt);
            self.pw.integration_parameters.dt = dt;
            self.pw.step();
            contact |= self
                .pw
                .narrow_phase
                .contact_pairs_with(self.robot_collider)
                .any(|p| p.has_any_active_contact());
            self.write_outlines();
        } else {
            // Nothing else moves: the robot's own body need not be in
            // the broad phase (its casts exclude it), so skip the step.
            self.pw.bodies[self.robot].set_translation(s.to, false);
        }
        (reached, contact)
    }

    /// Move every pedestrian one step; whether one ran into the robot.
    fn walk(&mut self, dt: f32) -> bool {
        let mut touched = false;
        for k in 0..self.pedestrians.len() {
            let body = self.pedestrians[k].body;
            let at = self.pw.bodies[body].translation();
            let want = self.pedestrians[k].desired(at, dt);
            let filter = QueryFilter::exclude_dynamic().exclude_rigid_body(body);
            let s = slide(&self.pw, filter, self.pedestrians[k].radius, at, want);
            touched |= s.hit == Some(self.robot_collider);
            let moved = (s.to - at).length();
            self.pw.bodies[body].set_next_kinematic_translation(s.to);
            // the next goal is chosen from where the pedestrian will be
            let (pw, rng, arena) = (&self.pw, &mut self.rng, self.arena);
            self.pedestrians[k].after_step(s.to, moved, want.length(), |from, r| {
                pick_goal(pw, arena, rng, from, r)
            });
        }
        touched
    }
}

/// Walls (thick, just outside the arena) and obstacle parts as fixed
/// colliders.
fn add_static(pw: &mut PhysicsWorld, world: &World) {
    let [w, h] = world.params().arena;
    let t = 1.0; // wall half thickness
    for (cx, cy, hx, hy) in [
        (w / 2.0, -t, w / 2.0 + 2.0 * t, t),
        (w / 2.0, h + t, w / 2.0 + 2.0 * t, t),
        (-t, h / 2.0, t, h / 2.0 + 2.0 * t),
        (w + t, h / 2.0, t, h / 2.0 + 2.0 * t),
    ] {
        pw.insert_collider(
            ColliderBuilder::cuboid(hx, hy).translation(Vector::new(cx, cy)),
            None,
        );
    }
    for o in world.obstacles() {
        for part in &o.parts {
            let pts: Vec<Vector> = part.iter().map(|&[x, y]| Vector::new(x, y)).collect();
            if let Some(c) = ColliderBuilder::convex_hull(&pts) {
                pw.insert_collider(c, None);
            }
        }
    }
}

/// Cast a disc of `radius` from `start` along `want`, sliding along what it
/// hits (see the module docs).
fn slide(
    pw: &PhysicsWorld,
    filter: QueryFilter,
    radius: f32,
    start: Vector,
    want: Vector,
) -> Slide {
    let ball = Ball::new(radius);
    let q = pw.query_pipeline_with_filter(filter);
    let mut at = start;
    let mut rest = want;
    let mut first_hit = None;
    for _ in 0..SLIDE_ITERATIONS {
        let len = rest.length();
        if len < 1e-7 {
            break;
        }
        let dir = rest / len;
        let options = ShapeCastOptions {
            max_time_of_impact: len,
            target_distance: SKIN,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: true,
        };
        match q.cast_shape(&Isometry::from_translation(at), dir, &ball, options) {
            None => {
                at += rest;
                break;
            }
            Some((handle, hit)) => {
                first_hit.get_or_insert(handle);
                let t = hit.time_of_impact;
                at += dir * t;
                rest -= dir * t;
                let n = hit.normal1;
                let into = rest.dot(n);
                if into < 0.0 {
                    rest -= n * into;
                }
                rest += n * 1e-4 * len.min(1.0);
            }
        }
    }
    Slide {
        to: at,
        hit: first_hit,
    }
}

/// A random free point for a body of `clearance`, away from `taken`
/// (centre, reach) discs.
fn free_spot(
    world: &World,
    rng: &mut SimRng,
    clearance: f32,
    taken: &[([f32; 2], f32)],
) -> Option<[f32; 2]> {
    use rand::RngExt;
    let [w, h] = world.params().arena;
    if 2.0 * clearance >= w || 2.0 * clearance >= h {
        return None;
    }
    for _ in 0..500 {
        let p = [
            rng.random_range(clearance..w - clearance),
            rng.random_range(clearance..h - clearance),
        ];
        let apart = taken
            .iter()
            .all(|(c, r)| ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt() > r + clearance);
        if apart && world.clearance(p).0 >= clearance {
            return Some(p);
        }
    }
    None
}

/// A goal for a pedestrian of `radius` at `from`: a random point of the
/// arena it can walk to in a straight line past the walls and obstacles
/// (the first of 40 tries; else the last point tried, and the walk slides).
fn pick_goal(
    pw: &PhysicsWorld,
    arena: [f32; 2],
    rng: &mut SimRng,
    from: Vector,
    radius: f32,
) -> Vector {
    use rand::RngExt;
    let ball = Ball::new(radius);
    let q = pw.query_pipeline_with_filter(QueryFilter::only_fixed());
    let mut goal = from;
    for _ in 0..40 {
        goal = Vector::new(
            rng.random_range(radius..arena[0] - radius),
            rng.random_range(radius..arena[1] - radius),
        );
        let d = goal - from;
        let len = d.length();
        if len < 0.5 {
            continue;
        }
        let options = ShapeCastOptions {
            max_time_of_impact: len,
            target_distance: SKIN,
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        if q.cast_shape(&Isometry::from_translation(from), d / len, &ball, options)
            .is_none()
        {
            return goal;
        }
    }
    goal
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldParams;

    fn world(obstacles: usize, movers: usize, boxes: usize) -> World {
        let p = WorldParams {
            arena: [6.0, 5.0],
            obstacles,
            size: [0.3, 0.9],
            movers,
            mover_speed: 1.0,
            boxes,
            ..WorldParams::default()
        };
        World::generate(&p, 4)
    }

    fn pose(x: f64, y: f64) -> Pose {
        Pose { x, y, theta: 0.0 }
    }

    #[test]
    fn the_robot_stops_at_a_wall_and_slides_along_it() {
        let w = world(0, 0, 0);
        let mut at = pose(3.0, 4.5);
        let mut ph = Physics::new(&w, 0.2, &at, 1);
        let mut contacts = 0;
        for _ in 0..20 {
            let to = pose(at.x + 0.1, at.y + 0.1);
            let (p, c) = ph.step(&at, &to, 0.05);
            contacts += c as usize;
            at = p;
            assert!(at.y <= 5.0 - 0.2 + 1e-4, "into the wall: y = {}", at.y);
        }
        assert!(at.y > 4.79, "it reaches the wall: y = {}", at.y);
        assert!(at.x > 4.9, "it slides along the wall: x = {}", at.x);
        assert!(contacts >= 15, "{contacts} contacts");
        // free motion is exact (the kinematics' own f64 pose)
        let from = pose(3.0, 2.5);
        ph.place(&from);
        let to = pose(3.0125, 2.5);
        assert_eq!(ph.step(&from, &to, 0.05), (to, false));
    }

    #[test]
    fn pedestrians_walk_and_never_walk_through_walls_or_obstacles() {
        let w = world(8, 6, 0);
        let robot = w.free_point(0.6, 1).unwrap();
        let robot = pose(robot[0] as f64, robot[1] as f64);
        let mut ph = Physics::new(&w, 0.2, &robot, 2);
        assert_eq!(ph.pedestrians(), 6);
        let start: Vec<[f32; 2]> = ph.outlines().iter().map(|m| m.center).collect();
        let mut walked = vec![0.0f32; 6];
        let mut last = start.clone();
        for step in 0..2000 {
            ph.step(&robot, &robot, 0.05);
            for (k, m) in ph.outlines().iter().enumerate() {
                let (c, _) = w.clearance(m.center);
                assert!(
                    c >= 0.2 * 0.99,
                    "pedestrian {k} at step {step}: clearance {c}"
                );
                let d = ((m.center[0] - last[k][0]).powi(2) + (m.center[1] - last[k][1]).powi(2))
                    .sqrt();
                assert!(d <= 1.0 * 0.05 + 1e-4, "a step longer than speed × dt: {d}");
                walked[k] += d;
                last[k] = m.center;
            }
        }
        // 100 s at 1 m/s: every pedestrian walks most of the time
        assert!(walked.iter().all(|&d| d > 40.0), "{walked:?}");
    }

    #[test]
    fn a_pushed_box_moves() {
        let w = world(0, 0, 1);
        let mut at = pose(1.0, 2.5);
        let mut ph = Physics::new(&w, 0.2, &at, 3);
        assert_eq!(ph.boxes(), 1);
        let b0 = ph.outlines()[0].center;
        let (dx, dy) = (b0[0] as f64 - at.x, b0[1] as f64 - at.y);
        let len = (dx * dx + dy * dy).sqrt();
        let mut contacts = 0;
        // drive at 0.3 m/s towards the box, 1 m past where it was
        for _ in 0..((len + 1.0) / 0.015) as usize {
            let to = pose(at.x + 0.015 * dx / len, at.y + 0.015 * dy / len);
            let (p, c) = ph.step(&at, &to, 0.05);
            contacts += c as usize;
            at = p;
        }
        let b1 = ph.outlines()[0].center;
        let moved = ((b1[0] - b0[0]).powi(2) + (b1[1] - b0[1]).powi(2)).sqrt();
        assert!(moved > 0.3, "the box moved {moved} m");
        assert!(contacts > 0, "pushing is a contact");
    }

    #[test]
    fn same_seed_same_walks() {
        let w = world(8, 5, 1);
        let robot = pose(0.5, 0.5);
        let run = |seed| {
            let mut ph = Physics::new(&w, 0.2, &robot, seed);
            for _ in 0..300 {
                ph.step(&robot, &robot, 0.05);
            }
            ph.outlines().to_vec()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }
}
