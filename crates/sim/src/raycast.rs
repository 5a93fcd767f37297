//! Fast ray casts against the static world that return exactly what the
//! world's `parry2d::shape::Compound` returns.
//!
//! The compound's cast walks its BVH and runs parry's GJK ray cast on every
//! part whose box the ray enters before the best hit so far; it returns the
//! smallest time of impact below `max_range`. Its value is GJK's, which no
//! closed form reproduces bit for bit, so this index only decides *which*
//! parts need GJK, and then calls the very same part cast the compound
//! calls (`part.cast_ray(pose, ray, …, solid)`) on them:
//!
//! 1. each part's bounding circle (grown by [`GROW`]) is tested against the
//!    ray, in one flat pass over structure-of-arrays data (vectorised);
//! 2. a part whose circle the ray crosses is clipped (Cyrus–Beck) against
//!    its half-planes, each pushed outwards by [`GROW`]: the entry of the
//!    grown part is a lower bound of the part's own entry, less by at least
//!    `GROW` (far more than GJK's tolerance and f32 rounding);
//! 3. the parts are cast in the order of those bounds, stopping at the first
//!    bound past the best hit found, and, as the compound's BVH does, only
//!    when the ray enters the part's box before the best hit (GJK sees hits
//!    on rays grazing a vertex that the box test rejects).
//!
//! The minimum over the parts cast is the compound's minimum: a part left
//! out has no hit nearer than the best (its grown entry is already past it,
//! or the ray misses it by more than `GROW`). The test
//! `fast_casts_equal_the_compounds` checks equality bit for bit on hundreds
//! of thousands of rays. No allocation happens per ray: the candidates sit
//! in a fixed array on the stack, and a ray with more candidates than it
//! holds (a world with very many parts along one ray) is cast by the
//! compound itself.

use parry2d::math::Vector;
use parry2d::query::{Ray, RayCast};
use parry2d::shape::{Compound, ConvexPolygon, Segment};

/// How far (metres) every part is grown for the culling tests.
pub(crate) const GROW: f32 = 1e-3;

/// Candidates a ray may have before it is handed to the compound.
const MAX_CANDIDATES: usize = 32;

/// Parts whose circles are tested in one vectorised pass.
const CHUNK: usize = 64;

/// Culling data for the parts of one compound.
#[derive(Clone, Debug, Default)]
pub(crate) struct RayIndex {
    /// Bounding circles, structure of arrays: centres and grown radii².
    cx: Vec<f32>,
    cy: Vec<f32>,
    r2: Vec<f32>,
    /// Each part's half-planes `n·x ≤ c`, grown: `planes[first[p]..first[p + 1]]`.
    planes: Vec<[f32; 3]>,
    first: Vec<u32>,
}

impl RayIndex {
    /// The index of `compound`'s parts (convex polygons and segments). A
    /// part of any other kind makes the index empty: every cast then goes
    /// to the compound.
    pub(crate) fn new(compound: &Compound) -> RayIndex {
        let mut index = RayIndex {
            first: vec![0],
            ..RayIndex::default()
        };
        for (pose, shape) in compound.shapes() {
            let points: Vec<Vector> = if let Some(poly) = shape.as_shape::<ConvexPolygon>() {
                poly.points().iter().map(|p| pose * *p).collect()
            } else if let Some(seg) = shape.as_shape::<Segment>() {
                vec![pose * seg.a, pose * seg.b]
            } else {
                return RayIndex::default();
            };
            index.push_part(&points);
        }
        index
    }

    fn push_part(&mut self, points: &[Vector]) {
        let n = points.len() as f32;
        let (sx, sy) = points
            .iter()
            .fold((0.0, 0.0), |(x, y), p| (x + p.x, y + p.y));
        let (cx, cy) = (sx / n, sy / n);
        let r = points
            .iter()
            .map(|p| ((p.x - cx).powi(2) + (p.y - cy).powi(2)).sqrt())
            .fold(0.0f32, f32::max);
        self.cx.push(cx);
        self.cy.push(cy);
        self.r2.push((r + 2.0 * GROW).powi(2));
        if let [a, b] = points {
            // a segment: the rectangle of half-width GROW around it
            let (tx, ty) = (b.x - a.x, b.y - a.y);
            let len = (tx * tx + ty * ty).sqrt().max(f32::MIN_POSITIVE);
            let (tx, ty) = (tx / len, ty / len);
            for (nx, ny, p) in [(-ty, tx, a), (ty, -tx, a), (tx, ty, b), (-tx, -ty, a)] {
                self.planes.push([nx, ny, nx * p.x + ny * p.y + GROW]);
            }
        } else {
            let area2: f32 = (0..points.len())
                .map(|i| {
                    let (p, q) = (points[i], points[(i + 1) % points.len()]);
                    p.x * q.y - q.x * p.y
                })
                .sum();
            let sign = if area2 >= 0.0 { 1.0 } else { -1.0 };
            for i in 0..points.len() {
                let (p, q) = (points[i], points[(i + 1) % points.len()]);
                let (ex, ey) = (q.x - p.x, q.y - p.y);
                let len = (ex * ex + ey * ey).sqrt().max(f32::MIN_POSITIVE);
                // outward normal of a counter-clockwise edge: (ey, -ex)
                let (nx, ny) = (sign * ey / len, -sign * ex / len);
                self.planes.push([nx, ny, nx * p.x + ny * p.y + GROW]);
            }
        }
        self.first.push(self.planes.len() as u32);
    }

    /// Whether the index covers `parts` parts (it was built from them).
    fn covers(&self, parts: usize) -> bool {
        self.cx.len() == parts && parts > 0
    }

    /// The grown part `p`'s entry along the ray (0 if the origin is
    /// inside), or `None` when the ray misses it or enters past `limit`.
    fn entry(&self, p: usize, o: [f32; 2], d: [f32; 2], limit: f32) -> Option<f32> {
        let (mut t0, mut t1) = (0.0f32, limit);
        let planes = &self.planes[self.first[p] as usize..self.first[p + 1] as usize];
        for &[nx, ny, c] in planes {
            let nd = nx * d[0] + ny * d[1];
            let gap = c - (nx * o[0] + ny * o[1]);
            if nd == 0.0 {
                if gap < 0.0 {
                    return None;
                }
            } else if nd < 0.0 {
                t0 = t0.max(gap / nd);
            } else {
                t1 = t1.min(gap / nd);
            }
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }

    /// Whether the ray crosses the grown bounding circles of `parts` (the
    /// first `parts.len()` entries of `out`); branch-free, so the loop is
    /// vectorised.
    fn crossed(&self, parts: std::ops::Range<usize>, o: [f32; 2], d: [f32; 2], out: &mut [bool]) {
        let (cx, cy, r2) = (
            &self.cx[parts.clone()],
            &self.cy[parts.clone()],
            &self.r2[parts],
        );
        for (((c, &x), &y), &r2) in out.iter_mut().zip(cx).zip(cy).zip(r2) {
            let (ox, oy) = (x - o[0], y - o[1]);
            let b = ox * d[0] + oy * d[1];
            let dist2 = ox * ox + oy * oy;
            // missed, or wholly behind the origin
            *c = (dist2 - b * b <= r2) & ((b >= 0.0) | (dist2 <= r2));
        }
    }

    /// The compound's `cast_local_ray(ray, max_range, solid = true)`, bit
    /// for bit (see the module docs).
    pub(crate) fn cast(&self, compound: &Compound, ray: &Ray, max_range: f32) -> Option<f32> {
        let shapes = compound.shapes();
        if !self.covers(shapes.len()) {
            return compound.cast_local_ray(ray, max_range, true);
        }
        let o = [ray.origin.x, ray.origin.y];
        let d = [ray.dir.x, ray.dir.y];
        let mut found = [(0.0f32, 0u32); MAX_CANDIDATES];
        let mut n = 0;
        let mut crossed = [false; CHUNK];
        for start in (0..self.cx.len()).step_by(CHUNK) {
            let end = (start + CHUNK).min(self.cx.len());
            self.crossed(start..end, o, d, &mut crossed);
            for (k, _) in crossed[..end - start].iter().enumerate().filter(|c| *c.1) {
                let p = start + k;
                let Some(t) = self.entry(p, o, d, max_range) else {
                    continue;
                };
                if n == MAX_CANDIDATES {
                    return compound.cast_local_ray(ray, max_range, true);
                }
                found[n] = (t, p as u32);
                n += 1;
            }
        }
        let found = &mut found[..n];
        found.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let aabbs = compound.aabbs();
        let mut best = max_range;
        for &(bound, p) in found.iter() {
            if bound >= best {
                break;
            }
            // the compound casts a part only when the ray enters its box
            // before the best hit (GJK can see a grazing hit the box misses)
            let entered = aabbs[p as usize].cast_local_ray(ray, best, true);
            if entered.is_none_or(|t| t >= best) {
                continue;
            }
            let (pose, part) = &shapes[p as usize];
            if let Some(t) = part.cast_ray(pose, ray, best, true)
                && t < best
            {
                best = t;
            }
        }
        (best < max_range).then_some(best)
    }
}

#[cfg(test)]
mod tests {
    use crate::world::{World, WorldParams};
    use parry2d::math::Vector;
    use parry2d::query::{Ray, RayCast};
    use rand::{RngExt, SeedableRng};

    /// Every ray's fast cast equals the compound's bit for bit, from free
    /// points, from points on and inside obstacles, and from outside the
    /// arena, in crowded and sparse worlds.
    #[test]
    fn fast_casts_equal_the_compounds() {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let (mut hits, mut rays) = (0, 0);
        for (seed, obstacles) in [(1, 28), (2, 28), (3, 60), (4, 5), (5, 0)] {
            let params = WorldParams {
                obstacles,
                ..WorldParams::default()
            };
            let world = World::generate(&params, seed);
            let compound = world.compound();
            let index = super::RayIndex::new(compound);
            assert!(index.covers(compound.shapes().len()));
            let [w, h] = params.arena;
            for k in 0..40_000 {
                let o = if k % 4 == 0 && !world.obstacles().is_empty() {
                    // near (on, inside) an obstacle's vertex
                    let ob = &world.obstacles()[k / 4 % world.obstacles().len()];
                    let part = &ob.parts[0];
                    let v = part[k / 8 % part.len()];
                    [
                        v[0] + rng.random_range(-0.01..0.01),
                        v[1] + rng.random_range(-0.01..0.01),
                    ]
                } else {
                    [
                        rng.random_range(-1.0..w + 1.0),
                        rng.random_range(-1.0..h + 1.0),
                    ]
                };
                let a = if k % 4 == 1 && !world.obstacles().is_empty() {
                    // grazing a vertex (GJK then may see a hit the part's box misses)
                    let ob = &world.obstacles()[k / 4 % world.obstacles().len()];
                    let part = &ob.parts[k / 8 % ob.parts.len()];
                    let v = part[k / 16 % part.len()];
                    let (dx, dy) = (v[0] - o[0], v[1] - o[1]);
                    dy.atan2(dx)
                        + rng.random_range(-2e-4..2e-4) / (dx * dx + dy * dy).sqrt().max(0.1)
                } else {
                    rng.random_range(0.0..std::f32::consts::TAU)
                };
                let ray = Ray::new(Vector::new(o[0], o[1]), Vector::new(a.cos(), a.sin()));
                let max_range = [8.0, 0.5, 30.0][k % 3];
                let fast = index.cast(compound, &ray, max_range);
                let slow = compound.cast_local_ray(&ray, max_range, true);
                assert_eq!(
                    fast.map(f32::to_bits),
                    slow.map(f32::to_bits),
                    "seed {seed}, ray {k} from {o:?} at {a} rad"
                );
                hits += fast.is_some() as usize;
                rays += 1;
            }
        }
        // the rays were not all misses (or all hits)
        assert!(hits > rays / 4 && hits < rays, "{hits} hits of {rays}");
    }
}
