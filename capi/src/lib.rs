//! The C ABI of comply, for a force controller's real-time loop: open a compliance map once,
//! query it every control period, close it at the end. `include/comply.h` declares it (generated
//! from this file by cbindgen; `tests/header.rs` fails when the checked-in header is stale).
//!
//! Conventions, as in the library: a wrench is `[fx, fy, fz, mx, my, mz]` — the force on the
//! moving part (N) and its moment about the part's reference point (N·m), world axes; a twist is
//! `[vx, vy, vz, wx, wy, wz]` — the reference point's velocity (m/s) and the angular velocity
//! (rad/s), world axes, normalised to `‖S v‖ = 1` (`S = diag(1, 1, 1, L, L, L)`).
//!
//! Every entry point catches panics (none is expected) and checks its pointers, so nothing
//! unwinds into C. [`comply_map_query`] allocates nothing, takes no lock and may be called on
//! one map from any number of threads at once.

#![warn(missing_docs)]

use comply::Map;
use comply::map::ResolutionMethod;
use comply::solve::Command;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// The most candidate states a [`ComplyHit`] lists (the library's `MAX_CANDIDATES`).
pub const COMPLY_MAX_CANDIDATES: usize = 8;
const _: () = assert!(COMPLY_MAX_CANDIDATES == comply::map::MAX_CANDIDATES);

/// What a call did. Negative values are errors; `COMPLY_OK` and `COMPLY_NO_ENTRY` are answers.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComplyStatus {
    /// The query found a state: `*out` holds it.
    ComplyOk = 0,
    /// No state's region reaches the wrench's cell or its 3⁶ − 1 neighbours: `*out` is cleared
    /// (`found` false). The controller should fall back to its own safe motion.
    ComplyNoEntry = 1,
    /// A pointer argument was null (or an index out of range): nothing was done.
    ComplyNullArgument = -1,
    /// A wrench component is NaN or infinite: the sensor reading is not a wrench.
    ComplyNotFinite = -2,
    /// A panic inside comply was caught (a bug): the map may still be used or closed.
    ComplyInternal = -3,
}

/// The command a hit's state has.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComplyCommand {
    /// Move toward state `next` along `twist`.
    ComplyTransition = 0,
    /// The goal state: move along `twist`, tracking the goal's direction while holding contact.
    ComplyTrack = 1,
    /// The goal state: hold still (`twist` is zero).
    ComplyHold = 2,
    /// No feasible path to the goal: `has_twist` is false.
    ComplyUnrecoverable = 3,
    /// The action closed-loop rollouts found best: move along `twist` while in the state (zero:
    /// press at the regulated force).
    ComplyRollout = 4,
}

/// How an ambiguous wrench's twist was chosen.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComplyResolution {
    /// Only one command explains the wrench (`ambiguous` is false).
    ComplyResolutionNone = 0,
    /// One twist satisfies every overlapping state's motion constraints.
    ComplyResolutionJoint = 1,
    /// The majority state's twist; some overlapping states' constraints may be violated.
    ComplyResolutionMajority = 2,
    /// Explained by the states' wrench cones: the twist of the state of the smallest cone (by
    /// dimension) among those whose cones hold the wrench.
    ComplyResolutionSimplest = 3,
}

/// The answer to one query: plain data, filled in place by [`comply_map_query`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComplyHit {
    /// Whether a state was found (`COMPLY_OK`); every other field is zero when not.
    pub found: bool,
    /// The state's report id (its position in the build report's `states`); for an ambiguous
    /// wrench resolved by the majority, the majority state.
    pub state: u32,
    /// The state's key (`s` and 10 hexadecimal digits, NUL-terminated), derived from its
    /// contacts: the same in every run of the task, where `state`, a rank by count, is not.
    pub key: [c_char; COMPLY_KEY_LEN],
    /// The state's command.
    pub command: ComplyCommand,
    /// For `COMPLY_TRANSITION`, the state the motion leads to; `UINT32_MAX` otherwise.
    pub next: u32,
    /// Whether `twist` holds a command (false for an unrecoverable state).
    pub has_twist: bool,
    /// The corrective twist `[v; ω]` (m/s, rad/s, world axes, about the reference point),
    /// `‖S v‖ = 1`; zero for `COMPLY_HOLD` and when `has_twist` is false.
    pub twist: [f64; 6],
    /// Scaled distance (N) from the sensed wrench to the state's nearest representative wrench.
    pub distance: f64,
    /// That representative contact wrench `[f; m]` (N, N·m, world axes): what the map expects to
    /// sense in this state at the applied force, without noise.
    pub signature: [f64; 6],
    /// Whether the wrench lies within the state's region (else the nearest state in the
    /// neighbourhood: an extrapolation).
    pub inside: bool,
    /// Whether a state's wrench cone, rather than one of its points, explains the wrench
    /// (`signature` is then the cone's point nearest it).
    pub cone: bool,
    /// Whether states with different commands explain the wrench (`twist` is their resolution).
    pub ambiguous: bool,
    /// How an ambiguous wrench's twist was chosen.
    pub resolution: ComplyResolution,
    /// How many entries of `candidate_states` and `candidate_weights` are used (1 to
    /// `COMPLY_MAX_CANDIDATES` when found).
    pub candidate_count: u32,
    /// The states that explain the wrench, most likely first.
    pub candidate_states: [u32; COMPLY_MAX_CANDIDATES],
    /// Their weights (share of sample counts, summing to 1 up to rounding).
    pub candidate_weights: [f64; COMPLY_MAX_CANDIDATES],
}

/// An open compliance map (opaque): from [`comply_map_open`], released by [`comply_map_close`].
pub struct ComplyMap {
    map: Map,
    /// Each state's key, made at open so that a query copies it without allocating.
    keys: Vec<[c_char; COMPLY_KEY_LEN]>,
}

/// Bytes of [`ComplyHit::key`]: the 11 characters of a key and its NUL.
pub const COMPLY_KEY_LEN: usize = 12;

/// Every state's key as C strings.
fn state_keys(map: &Map) -> Vec<[c_char; COMPLY_KEY_LEN]> {
    map.body()
        .states
        .iter()
        .map(|s| {
            let mut key = [0 as c_char; COMPLY_KEY_LEN];
            for (k, b) in s.key().bytes().take(COMPLY_KEY_LEN - 1).enumerate() {
                key[k] = b as c_char;
            }
            key
        })
        .collect()
}

const EMPTY_HIT: ComplyHit = ComplyHit {
    found: false,
    state: 0,
    key: [0; COMPLY_KEY_LEN],
    command: ComplyCommand::ComplyTransition,
    next: u32::MAX,
    has_twist: false,
    twist: [0.0; 6],
    distance: 0.0,
    signature: [0.0; 6],
    inside: false,
    cone: false,
    ambiguous: false,
    resolution: ComplyResolution::ComplyResolutionNone,
    candidate_count: 0,
    candidate_states: [0; COMPLY_MAX_CANDIDATES],
    candidate_weights: [0.0; COMPLY_MAX_CANDIDATES],
};

/// Writes `message` into the caller's buffer `err` of `err_len` bytes, NUL-terminated, cut at a
/// UTF-8 character boundary if it does not fit. Nothing when `err` is null or `err_len` is 0.
///
/// # Safety
/// `err` is null or points to `err_len` writable bytes.
unsafe fn write_message(err: *mut c_char, err_len: usize, message: &str) {
    if err.is_null() || err_len == 0 {
        return;
    }
    let mut n = message.len().min(err_len - 1);
    while !message.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: the caller gives `err_len` writable bytes; `n + 1 <= err_len`.
    unsafe {
        std::ptr::copy_nonoverlapping(message.as_ptr(), err.cast::<u8>(), n);
        *err.add(n) = 0;
    }
}

/// Opens the `.cmap` file at `path` (a NUL-terminated UTF-8 path) and indexes it for queries.
///
/// Returns the map, or NULL when the file cannot be read, is not a compliance map, or is damaged;
/// then the sentence saying why (naming the file) is written to `err`, `err_len` bytes including
/// the terminating NUL (cut to fit; `err` may be NULL). Allocates: call it before the control
/// loop starts.
///
/// # Safety
/// `path` is null or a NUL-terminated string; `err` is null or points to `err_len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_open(
    path: *const c_char,
    err: *mut c_char,
    err_len: usize,
) -> *mut ComplyMap {
    let opened = catch_unwind(AssertUnwindSafe(|| -> Result<Box<ComplyMap>, String> {
        if path.is_null() {
            return Err("comply_map_open: the path is NULL".into());
        }
        // SAFETY: a non-null `path` is a NUL-terminated string (the caller's contract).
        let path = unsafe { CStr::from_ptr(path) };
        let path = path.to_str().map_err(|_| {
            format!(
                "`{}` is not a UTF-8 path",
                String::from_utf8_lossy(path.to_bytes())
            )
        })?;
        let map = Map::read(Path::new(path)).map_err(|e| e.to_string())?;
        let keys = state_keys(&map);
        Ok(Box::new(ComplyMap { map, keys }))
    }));
    let message = match opened {
        Ok(Ok(map)) => return Box::into_raw(map),
        Ok(Err(message)) => message,
        Err(_) => "comply_map_open: an internal error (a panic) was caught".to_string(),
    };
    // SAFETY: the caller's contract on `err`.
    unsafe { write_message(err, err_len, &message) };
    std::ptr::null_mut()
}

/// Looks up the command for the sensed wrench `w` (`[f; m]`, N and N·m, world axes about the
/// reference point) and writes the answer into `*out`.
///
/// Returns `COMPLY_OK` (a state found), `COMPLY_NO_ENTRY` (none: `out->found` is false), or an
/// error status, `*out` then untouched (`COMPLY_NULL_ARGUMENT`) or cleared. Allocates nothing,
/// takes no lock, and is safe to call on one map from many threads at once: the map is read-only.
///
/// # Safety
/// `map` is null or a map from [`comply_map_open`] not yet closed; `w` is null or points to 6
/// doubles; `out` is null or points to a writable [`ComplyHit`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_query(
    map: *const ComplyMap,
    w: *const f64,
    out: *mut ComplyHit,
) -> ComplyStatus {
    if map.is_null() || w.is_null() || out.is_null() {
        return ComplyStatus::ComplyNullArgument;
    }
    // SAFETY: non-null pointers as the caller's contract says; `ComplyHit` is plain data, so a
    // write through `out` needs no drop of what was there.
    let (map, out) = unsafe { (&*map, &mut *out) };
    // SAFETY: `w` points to 6 doubles.
    let wrench: [f64; 6] = unsafe { std::ptr::read_unaligned(w.cast::<[f64; 6]>()) };
    *out = EMPTY_HIT;
    if wrench.iter().any(|x| !x.is_finite()) {
        return ComplyStatus::ComplyNotFinite;
    }
    match catch_unwind(AssertUnwindSafe(|| fill(map, &wrench, out))) {
        Ok(status) => status,
        Err(_) => {
            *out = EMPTY_HIT;
            ComplyStatus::ComplyInternal
        }
    }
}

/// The query, written into `out` (cleared by the caller).
fn fill(opened: &ComplyMap, wrench: &[f64; 6], out: &mut ComplyHit) -> ComplyStatus {
    let map = &opened.map;
    let Some(hit) = map.query(wrench) else {
        return ComplyStatus::ComplyNoEntry;
    };
    let command = &map.state(hit.state).command;
    out.found = true;
    out.state = hit.state.0;
    out.key = opened.keys[hit.state.index()];
    out.command = match command {
        Command::Transition { .. } => ComplyCommand::ComplyTransition,
        Command::Track { .. } => ComplyCommand::ComplyTrack,
        Command::Hold => ComplyCommand::ComplyHold,
        Command::Unrecoverable => ComplyCommand::ComplyUnrecoverable,
        Command::Rollout { .. } => ComplyCommand::ComplyRollout,
    };
    out.next = command.next().map_or(u32::MAX, |n| n.0);
    if let Some(t) = hit.twist {
        out.has_twist = true;
        out.twist = t.into();
    }
    out.distance = hit.distance;
    out.signature = hit.signature.into();
    out.inside = hit.inside;
    out.cone = hit.cone;
    out.ambiguous = hit.ambiguous;
    out.resolution = match hit.resolution {
        None => ComplyResolution::ComplyResolutionNone,
        Some(ResolutionMethod::Joint) => ComplyResolution::ComplyResolutionJoint,
        Some(ResolutionMethod::Majority) => ComplyResolution::ComplyResolutionMajority,
        Some(ResolutionMethod::Simplest) => ComplyResolution::ComplyResolutionSimplest,
    };
    let candidates = hit.candidates.as_slice();
    out.candidate_count = candidates.len() as u32;
    for (k, c) in candidates.iter().enumerate() {
        out.candidate_states[k] = c.state.0;
        out.candidate_weights[k] = c.weight;
    }
    ComplyStatus::ComplyOk
}

/// The key of state `state` (a NUL-terminated `s` and 10 hexadecimal digits, as
/// [`ComplyHit::key`]), owned by the map and valid until [`comply_map_close`]; NULL for a null
/// map or a state the map does not have. Allocates nothing.
///
/// # Safety
/// `map` is null or a map from [`comply_map_open`] not yet closed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_key(map: *const ComplyMap, state: u32) -> *const c_char {
    if map.is_null() {
        return std::ptr::null();
    }
    // SAFETY: the caller's contract.
    let keys = unsafe { &(*map).keys };
    keys.get(state as usize)
        .map_or(std::ptr::null(), |k| k.as_ptr())
}

/// How many representative contact wrenches the map holds (0 for a null map): the points that
/// [`comply_map_point`] reads, e.g. to test a controller with the wrenches the map expects.
///
/// # Safety
/// `map` is null or a map from [`comply_map_open`] not yet closed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_points(map: *const ComplyMap) -> usize {
    if map.is_null() {
        return 0;
    }
    // SAFETY: the caller's contract.
    unsafe { (*map).map.body().points.len() }
}

/// Writes representative contact wrench `i` (`[f; m]`, N and N·m, world axes, noise-free) and
/// its state's id into `w` and `*state` (`state` may be NULL). Returns `COMPLY_OK`, or
/// `COMPLY_NULL_ARGUMENT` for a null map or `w` or an index `i` ≥ [`comply_map_points`].
///
/// # Safety
/// `map` is null or an open map; `w` is null or points to 6 writable doubles; `state` is null or
/// points to a writable `uint32_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_point(
    map: *const ComplyMap,
    i: usize,
    w: *mut f64,
    state: *mut u32,
) -> ComplyStatus {
    if map.is_null() || w.is_null() {
        return ComplyStatus::ComplyNullArgument;
    }
    // SAFETY: the caller's contract.
    let map = unsafe { &(*map).map };
    let body = map.body();
    let Some(p) = body.points.get(i) else {
        return ComplyStatus::ComplyNullArgument;
    };
    let wrench: [f64; 6] = map
        .scale()
        .unscale_wrench(&comply::math::Wrench::from(*p))
        .into();
    // SAFETY: `w` points to 6 writable doubles; `state` is null or writable.
    unsafe {
        std::ptr::write_unaligned(w.cast::<[f64; 6]>(), wrench);
        if !state.is_null() {
            *state = body.point_states[i].0;
        }
    }
    ComplyStatus::ComplyOk
}

/// Writes the map's length scale `L` (m: `S = diag(1, 1, 1, L, L, L)` scales moments to forces
/// and angular to linear velocities) and its sensor radius (the force-sensor error bound,
/// scaled N) into `*length_scale` and `*sensor_radius` (either may be NULL). Returns
/// `COMPLY_OK`, or `COMPLY_NULL_ARGUMENT` for a null map.
///
/// # Safety
/// `map` is null or an open map; each out pointer is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_scales(
    map: *const ComplyMap,
    length_scale: *mut f64,
    sensor_radius: *mut f64,
) -> ComplyStatus {
    if map.is_null() {
        return ComplyStatus::ComplyNullArgument;
    }
    // SAFETY: the caller's contract.
    unsafe {
        let meta = &(*map).map.body().meta;
        if !length_scale.is_null() {
            *length_scale = meta.length_scale;
        }
        if !sensor_radius.is_null() {
            *sensor_radius = meta.sensor_radius;
        }
    }
    ComplyStatus::ComplyOk
}

/// Closes a map from [`comply_map_open`], releasing its memory. NULL is ignored.
///
/// # Safety
/// `map` is null or a map from [`comply_map_open`], not used again after this call (and not
/// being queried on another thread).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn comply_map_close(map: *mut ComplyMap) {
    if map.is_null() {
        return;
    }
    // SAFETY: `map` came from `Box::into_raw` in `comply_map_open` and is closed once.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(map) })));
}

/// The comply version that built this library, e.g. `0.1.0` (a static NUL-terminated string:
/// do not free it).
#[unsafe(no_mangle)]
pub extern "C" fn comply_version() -> *const c_char {
    VERSION.as_ptr().cast()
}

/// [`comply::VERSION`] with a terminating NUL, made at compile time.
static VERSION: [u8; comply::VERSION.len() + 1] = {
    let mut out = [0u8; comply::VERSION.len() + 1];
    let text = comply::VERSION.as_bytes();
    let mut i = 0;
    while i < text.len() {
        out[i] = text[i];
        i += 1;
    }
    out
};
