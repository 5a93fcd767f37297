//! Why a run found the structure it found and, when that differs from the
//! expected structure, which criterion of the decision rule failed, with
//! its numbers and a hint where a cause is known (sensor noise, the search
//! window, too little data). Feeds `detection` in `summary.json` and the
//! report's "Why" section, so both say the same.

use crate::command::Command;
use crate::config::{SensorSpec, Single};
use crate::experiment::pipeline::Outcome;
use crate::experiment::scale;
use crate::experiment::summary::{DetectionSummary, Mismatch};
use crate::structure::{Detection, Structure, Tables, break_between, explain};

/// Fewer tuples than this for a command is "little data" in hints.
const FEW_TUPLES: u64 = 100;

/// What the hints may point at, beyond the tables.
pub struct Context<'a> {
    /// The command alphabet.
    pub alphabet: &'a [[f64; 2]],
    /// Tuples learned per command.
    pub counts: &'a [u64],
    /// The simulated sensor's noise σ (`None` for a real log or no noise).
    pub noise_std: Option<f32>,
    /// The search radius, rows and columns.
    pub window: [usize; 2],
    /// Per command, the share of its map's certainty on the window's edge
    /// (`dds::learn::scale`).
    pub window_edge: &'a [f64],
    /// Whether `learner.adapt_interval` is in force (a hint never advises
    /// a setting already in force).
    pub adapt_interval: bool,
    /// The tuple interval learned at, frames (1 cannot be shortened).
    pub interval_frames: usize,
}

/// The `detection` summary of run `o` of `exp`.
pub fn summary(exp: &Single, o: &Outcome) -> DetectionSummary {
    let ctx = Context {
        alphabet: &exp.alphabet,
        counts: &o.counts,
        noise_std: noise_std(exp),
        window: [exp.window.rows, exp.window.cols],
        window_edge: &o.window_edge,
        adapt_interval: exp.adapt_interval,
        interval_frames: exp.interval_frames,
    };
    let d = explain(&o.tables, exp.contrast);
    let m = mismatches(&o.tables, &d, &exp.expected, &ctx);
    DetectionSummary::new(&d, &exp.alphabet, m)
}

/// The simulated sensor's noise σ, if any (never for a real log).
fn noise_std(exp: &Single) -> Option<f32> {
    if exp.real.is_some() {
        return None;
    }
    let s = match &exp.scenario.sensor {
        SensorSpec::RangeFinder(r) => r.noise_std,
        SensorSpec::Camera2d(c) => c.noise_std,
        SensorSpec::Camera { noise_std, .. } | SensorSpec::FieldSampler { noise_std, .. } => {
            *noise_std
        }
    };
    (s > 0.0).then_some(s)
}

fn name(a: &[[f64; 2]], j: usize) -> String {
    Command(a[j]).to_string()
}

fn names(a: &[[f64; 2]], js: &[usize]) -> String {
    let v: Vec<String> = js.iter().map(|&j| name(a, j)).collect();
    format!("{{{}}}", v.join(", "))
}

/// Every difference between `d.structure` and `expected`, explained.
pub fn mismatches(t: &Tables, d: &Detection, expected: &Structure, ctx: &Context) -> Vec<Mismatch> {
    let mut out = null_mismatch(t, d, expected, ctx);
    out.extend(redundancy_mismatches(d, expected, ctx));
    out.extend(pair_mismatches(t, d, expected, ctx));
    out
}

fn mismatch(criterion: &str, message: String, hint: Option<String>) -> Mismatch {
    Mismatch {
        criterion: criterion.to_string(),
        message,
        hint,
    }
}

/// A ratio as text (∞ above a zero).
fn ratio(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.2}")
    } else {
        "∞".to_string()
    }
}

/// Rule 1: the null commands.
fn null_mismatch(t: &Tables, d: &Detection, expected: &Structure, ctx: &Context) -> Vec<Mismatch> {
    let (want, got) = (&expected.null_commands, &d.structure.null_commands);
    if want == got {
        return vec![];
    }
    let a = ctx.alphabet;
    let c = d.contrast;
    let chosen = match &d.null_break {
        Some(b) => {
            let (lo, hi) = (&d.identity_sorted[b.index - 1], &d.identity_sorted[b.index]);
            format!(
                "the largest ratio break among the sorted identity distances (where the maps are known) is {}, between {} ({:.3} cells) and {} ({:.3} cells), {} the contrast c = {c}",
                ratio(b.ratio),
                name(a, lo.command),
                lo.known_cells,
                name(a, hi.command),
                hi.known_cells,
                if b.accepted { "at least" } else { "below" }
            )
        }
        None => "there are too few commands for a break".to_string(),
    };
    // The break above the expected null commands, when it is not the one
    // chosen.
    let chosen_m = d.null_break.as_ref().map(|b| b.index);
    let needed = break_between(t, want)
        .filter(|_| chosen_m != Some(want.len()) || sorted_prefix(d) != *want)
        .map(|r| {
            format!(
                "; the break above the expected null commands is {}",
                ratio(r)
            )
        });
    let message = if got.is_empty() {
        format!(
            "expected null {} not found: {chosen}{}",
            names(a, want),
            needed.unwrap_or_default()
        )
    } else if want.is_empty() {
        format!(
            "found null {} where none was expected: {chosen}",
            names(a, got)
        )
    } else {
        format!(
            "found null {} instead of {}: {chosen}{}",
            names(a, got),
            names(a, want),
            needed.unwrap_or_default()
        )
    };
    vec![mismatch("null", message, null_hint(want, got, ctx, c))]
}

/// The commands below the chosen break, sorted by index.
fn sorted_prefix(d: &Detection) -> Vec<usize> {
    let m = d.null_break.as_ref().map_or(0, |b| b.index);
    let mut v: Vec<usize> = d.identity_sorted[..m].iter().map(|e| e.command).collect();
    v.sort_unstable();
    v
}

fn null_hint(want: &[usize], got: &[usize], ctx: &Context, c: f64) -> Option<String> {
    let missing: Vec<usize> = want.iter().copied().filter(|j| !got.contains(j)).collect();
    if missing.is_empty() {
        return None;
    }
    if let Some(s) = ctx.noise_std {
        return Some(format!(
            "noise: sensor noise (σ = {s}) makes a still robot's map move a little; more data (`duration_s`), a lower `noise_std` or a lower `structure.contrast` (now {c}) would help"
        ));
    }
    few_tuples(&missing, ctx).or_else(|| {
        Some(format!(
            "a lower `structure.contrast` (now {c}) accepts a smaller break"
        ))
    })
}

/// "data: …" when a command among `js` has few tuples.
fn few_tuples(js: &[usize], ctx: &Context) -> Option<String> {
    let few: Vec<String> = js
        .iter()
        .filter(|&&j| ctx.counts[j] < FEW_TUPLES)
        .map(|&j| format!("{} has {} tuples", name(ctx.alphabet, j), ctx.counts[j]))
        .collect();
    (!few.is_empty()).then(|| format!("data: {}; more data would help", few.join(", ")))
}

/// Rule 2: groups of moving commands (groups of null commands follow from
/// rule 1 and are not repeated).
fn redundancy_mismatches(d: &Detection, expected: &Structure, ctx: &Context) -> Vec<Mismatch> {
    let a = ctx.alphabet;
    let moving_group = |g: &&Vec<usize>| !g.iter().all(|j| expected.null_commands.contains(j));
    let mut out = Vec::new();
    for g in expected.redundant_groups.iter().filter(moving_group) {
        if d.structure.redundant_groups.contains(g) {
            continue;
        }
        let tests: Vec<String> = d
            .redundancy
            .iter()
            .filter(|r| g.contains(&r.command))
            .map(|r| {
                format!(
                    "{}: nearest {}, D_cmd {:.3} vs threshold min(D(φ, Id))/c {:.3}",
                    name(a, r.command),
                    name(a, r.nearest),
                    r.distance,
                    r.threshold
                )
            })
            .collect();
        let message = format!(
            "expected redundant group {} not found ({})",
            names(a, g),
            tests.join("; ")
        );
        out.push(mismatch("redundant", message, few_tuples(g, ctx)));
    }
    for g in &d.structure.redundant_groups {
        if !expected.redundant_groups.contains(g)
            && !g.iter().all(|j| d.structure.null_commands.contains(j))
        {
            let message = format!(
                "found redundant group {} where it was not expected",
                names(a, g)
            );
            out.push(mismatch("redundant", message, None));
        }
    }
    out
}

/// Rule 3: reversible pairs, missed and in excess.
fn pair_mismatches(
    t: &Tables,
    d: &Detection,
    expected: &Structure,
    ctx: &Context,
) -> Vec<Mismatch> {
    let a = ctx.alphabet;
    let mut out = Vec::new();
    for &(j, k) in &expected.reversible_pairs {
        if d.structure.reversible_pairs.contains(&(j, k)) {
            continue;
        }
        let why = missed_pair(t, d, j, k, a);
        let message = format!(
            "expected pair ⟨{}, {}⟩ not found: {why}",
            name(a, j),
            name(a, k)
        );
        out.push(mismatch("reversible", message, pair_hint(t, j, k, ctx)));
    }
    for &(j, k) in &d.structure.reversible_pairs {
        if !expected.reversible_pairs.contains(&(j, k)) {
            let margins: Vec<String> = [j, k]
                .iter()
                .filter_map(|&x| d.reversers.iter().find(|r| r.command == x))
                .map(|r| format!("{:.3}", r.margin))
                .collect();
            let message = format!(
                "found pair ⟨{}, {}⟩ where it was not expected: mutual best reversers (margins {})",
                name(a, j),
                name(a, k),
                margins.join(" and ")
            );
            out.push(mismatch("reversible", message, None));
        }
    }
    out
}

/// Why `(j, k)` is not a pair: a null member, or a best reverser elsewhere.
fn missed_pair(t: &Tables, d: &Detection, j: usize, k: usize, a: &[[f64; 2]]) -> String {
    let null: Vec<String> = [j, k]
        .iter()
        .filter(|x| d.structure.null_commands.contains(x))
        .map(|&x| name(a, x))
        .collect();
    if !null.is_empty() {
        return format!(
            "{} detected null (null commands are never paired)",
            null.join(" and ")
        );
    }
    let mut why = Vec::new();
    for (x, y) in [(j, k), (k, j)] {
        let Some(r) = d.reversers.iter().find(|r| r.command == x) else {
            continue;
        };
        if r.best.command == Some(y) {
            continue;
        }
        let best = r
            .best
            .command
            .map_or("doing nothing".to_string(), |b| name(a, b));
        why.push(format!(
            "the best reverser of {} is {best} (A = {:.3}), not {} (A = {:.3}, {:.3} more)",
            name(a, x),
            r.best.a,
            name(a, y),
            t.anti_distance[x][y],
            t.anti_distance[x][y] - r.best.a
        ));
    }
    if why.is_empty() {
        "they are redundant with each other".to_string()
    } else {
        why.join("; ")
    }
}

fn pair_hint(t: &Tables, j: usize, k: usize, ctx: &Context) -> Option<String> {
    let a = ctx.alphabet;
    let out = scale::leaving(a, ctx.window_edge);
    let reference = scale::reference(a, ctx.window_edge);
    let leaving: Vec<String> = [j, k]
        .iter()
        .filter(|x| out.contains(x))
        .map(|&x| {
            format!(
                "{} ({:.0} % of its map's certainty on the edge{})",
                name(a, x),
                100.0 * ctx.window_edge[x],
                reference.map_or(String::new(), |r| format!(
                    ", the still command's {:.0} %",
                    100.0 * r
                ))
            )
        })
        .collect();
    let shorter = (ctx.interval_frames > 1).then_some("a shorter `learner.tuple_interval_s`");
    let larger = "a larger `learner.search_radius_cells`";
    if !leaving.is_empty() {
        let adapt = (!ctx.adapt_interval).then_some("`learner.adapt_interval = true`");
        let fixes: Vec<&str> = [adapt, shorter, Some(larger)]
            .into_iter()
            .flatten()
            .collect();
        return Some(format!(
            "window: the motion leaves the search window for {}; {} would help",
            leaving.join(", "),
            or_list(&fixes)
        ));
    }
    let radius = ctx.window[0].max(ctx.window[1]) as f64;
    // The still command's identity distance is what noise alone moves a map.
    let floor = a
        .iter()
        .position(|c| c[0] == 0.0 && c[1] == 0.0)
        .map_or(0.0, |z| t.identity_raw[z]);
    let motion = t.identity_raw[j].max(t.identity_raw[k]) - floor;
    if motion > 0.6 * radius {
        let fixes: Vec<&str> = [Some(larger), shorter].into_iter().flatten().collect();
        return Some(format!(
            "window: the motion over one tuple ({motion:.1} cells{}) is close to the search radius ({radius} cells); {} would help",
            if floor > 0.0 {
                format!(" beyond the still command's {floor:.1}")
            } else {
                String::new()
            },
            or_list(&fixes)
        ));
    }
    if let Some(h) = few_tuples(&[j, k], ctx) {
        return Some(h);
    }
    ctx.noise_std.map(|s| {
        format!("noise: sensor noise (σ = {s}) blurs the maps; more data or less noise would help")
    })
}

/// "a", "a or b", "a, b or c".
fn or_list(xs: &[&str]) -> String {
    match xs {
        [] => String::new(),
        [x] => x.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}
