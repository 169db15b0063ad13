//! Host side of the sampling shaders: buffers, pipelines, batched dispatch.

use super::each::{EACH_WORDS, GpuOutcome, read_outcomes};
use super::error::GpuError;
use super::layout::{GpuParams, GpuScene, LLVMPIPE_LOOP_LIMIT, RngParams};
use super::shaders::{self, binding};
use super::table::{TABLE_CAPACITY, read_table, table_words};
use crate::sample::{SampleRange, StateHistogram};
use crate::task::Task;
use wgpu::util::DeviceExt;

/// Invocations per workgroup of every entry point (WGSL `WORKGROUP`).
pub const WORKGROUP: u32 = 64;
/// Workgroups per row of a 2-D dispatch (under the 65 535 limit).
const ROW_GROUPS: u32 = 32_768;
/// The most representatives per state the GPU table keeps.
pub const MAX_GPU_KEEP: usize = 256;
/// Words per sample of shaders/rng_check.wgsl's output: the four words, then `unit(w.x)` and
/// `unit_open(w.y)` as f32 bits and two zeros (WGSL `RNG_CHECK_VEC4S` vectors).
pub const RNG_CHECK_WORDS: usize = 8;

/// A pipeline with its bindings, output buffer and the staging buffer it is read back through.
struct Pass {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    output: wgpu::Buffer,
    staging: wgpu::Buffer,
}

/// One draw's words from the GPU generator, with the bits of `unit(words[0])` and
/// `unit_open(words[1])` as f32.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RngDraw {
    /// WGSL `words(seed, index, draw)`: `pcg4d` of `[seed, index lo, index hi, draw]`, to equal
    /// `random::words` bit for bit.
    pub words: [u32; 4],
    /// `bitcast<u32>` of WGSL `unit(words[0])` and `unit_open(words[1])`.
    pub unit_bits: [u32; 2],
}

/// Samples a task on a GPU device.
pub struct GpuSampler<'a> {
    device: &'a wgpu::Device,
    queue: &'a wgpu::Queue,
    task: &'a Task,
    params: GpuParams,
    params_buffer: wgpu::Buffer,
    geometry: [wgpu::Buffer; 5],
    capacity: u32,
    /// WGSL `MOVING_BOX` (see [`GpuScene::moving_box`]).
    moving_box: bool,
    /// The sampling pipeline and its state table, built on first use.
    aggregate: std::cell::OnceCell<Pass>,
}

fn dispatch_shape(count: u32) -> (u32, u32, u32) {
    let groups = count.div_ceil(WORKGROUP).max(1);
    let x = groups.min(ROW_GROUPS);
    (x, groups.div_ceil(x), x * WORKGROUP)
}

fn storage(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    // Empty bindings are invalid: give every buffer at least one element's room.
    let mut data = bytes.to_vec();
    if data.is_empty() {
        data.resize(16, 0);
    }
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &data,
        usage: wgpu::BufferUsages::STORAGE,
    })
}

/// A compute pipeline of `source` with its pipeline-overridable `constants`.
fn pipeline(
    device: &wgpu::Device,
    label: &str,
    source: String,
    constants: &[(&str, f64)],
) -> Result<wgpu::ComputePipeline, GpuError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let p = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            ..Default::default()
        },
        cache: None,
    });
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Wgpu(format!("{label}: {e}"))),
        None => Ok(p),
    }
}

/// Maps `buffer` and copies its contents out as words.
fn read_words(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Result<Vec<u32>, GpuError> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Wgpu(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Wgpu(e.to_string()))?
        .map_err(|e| GpuError::Wgpu(e.to_string()))?;
    let words = {
        let view = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Wgpu(e.to_string()))?;
        bytemuck::cast_slice::<u8, u32>(&view).to_vec()
    };
    buffer.unmap();
    Ok(words)
}

impl<'a> GpuSampler<'a> {
    /// Uploads the task's geometry. Fails for tasks the GPU path does not take.
    pub fn new(
        device: &'a wgpu::Device,
        queue: &'a wgpu::Queue,
        task: &'a Task,
    ) -> Result<Self, GpuError> {
        Self::with_capacity(device, queue, task, TABLE_CAPACITY)
    }

    /// As [`GpuSampler::new`] with a state table of `capacity` slots.
    pub fn with_capacity(
        device: &'a wgpu::Device,
        queue: &'a wgpu::Queue,
        task: &'a Task,
        capacity: u32,
    ) -> Result<Self, GpuError> {
        if task.sampling.keep > MAX_GPU_KEEP {
            return Err(GpuError::Unsupported(format!(
                "sampling.keep = {} representatives per state; the GPU path keeps at most {MAX_GPU_KEEP}",
                task.sampling.keep
            )));
        }
        let scene = GpuScene::new(task)?;
        let adapter = device.adapter_info();
        if adapter.name.contains("llvmpipe") && scene.loop_bound > LLVMPIPE_LOOP_LIMIT {
            return Err(GpuError::Unsupported(format!(
                "a sample of this scene may run up to {} shader loop iterations (its meshes have many features), and {} ends every shader after {LLVMPIPE_LOOP_LIMIT}, which would truncate the sweep silently; use a hardware GPU or the CPU backend",
                scene.loop_bound, adapter.name
            )));
        }
        let pose = &task.scene.moving.pose;
        let q = pose.rotation.quaternion();
        let u = &task.uncertainty;
        let p = pose.translation.vector;
        let d = task.motion.direction;
        let [cx, cy, cz] = scene.moving_center;
        let [hx, hy, hz] = scene.moving_half;
        let params = GpuParams {
            moving_center: [
                cx,
                cy,
                cz,
                // 1: the moving part is its bounding box (closed-form projections); 0: project
                // its vertices.
                if task.scene.moving.primitive.is_box() {
                    1.0
                } else {
                    0.0
                },
            ],
            moving_half: [hx, hy, hz, 0.0],
            nominal_position: [p.x as f32, p.y as f32, p.z as f32, 0.0],
            nominal_rotation: [q.i as f32, q.j as f32, q.k as f32, q.w as f32],
            direction: [d.x as f32, d.y as f32, d.z as f32, 0.0],
            uncertainty: [
                u.position as f32,
                u.orientation as f32,
                u.velocity as f32,
                task.motion.travel as f32,
            ],
            seed: task.sampling.seed,
            delta: task.contact.tolerance as f32,
            piece_count: scene.pieces.len() as u32,
            capacity,
            keep: task.sampling.keep as u32,
            moving: scene.moving,
            ..Default::default()
        };
        let params_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: std::mem::size_of::<GpuParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let geometry = [
            storage(device, "points", bytemuck::cast_slice(&scene.points)),
            storage(device, "faces", bytemuck::cast_slice(&scene.faces)),
            storage(device, "edges", bytemuck::cast_slice(&scene.edges)),
            storage(device, "pieces", bytemuck::cast_slice(&scene.pieces)),
            storage(device, "lifts", bytemuck::cast_slice(&scene.lifts)),
        ];
        Ok(GpuSampler {
            device,
            queue,
            task,
            params,
            params_buffer,
            geometry,
            capacity,
            moving_box: scene.moving_box,
            aggregate: Default::default(),
        })
    }

    fn bind_group(
        &self,
        pipeline: &wgpu::ComputePipeline,
        output: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: binding::PARAMS,
            resource: self.params_buffer.as_entire_binding(),
        }];
        let geometry = [
            binding::POINTS,
            binding::FACES,
            binding::EDGES,
            binding::PIECES,
            binding::LIFTS,
        ];
        for (&at, b) in geometry.iter().zip(&self.geometry) {
            entries.push(wgpu::BindGroupEntry {
                binding: at,
                resource: b.as_entire_binding(),
            });
        }
        entries.push(wgpu::BindGroupEntry {
            binding: binding::OUTPUT,
            resource: output.as_entire_binding(),
        });
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sampling"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        })
    }

    /// Runs `pass` over samples `[base, base + count)`, then copies its output to its staging
    /// buffer and reads it back.
    fn dispatch(
        &self,
        pass: &Pass,
        base: u64,
        count: u32,
        clear: bool,
    ) -> Result<Vec<u32>, GpuError> {
        let (x, y, row) = dispatch_shape(count);
        let params = GpuParams {
            base_lo: base as u32,
            base_hi: (base >> 32) as u32,
            count,
            row,
            ..self.params
        };
        self.queue
            .write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&params));
        let mut encoder = self.device.create_command_encoder(&Default::default());
        if clear {
            encoder.clear_buffer(&pass.output, 0, None);
        }
        {
            let mut compute = encoder.begin_compute_pass(&Default::default());
            compute.set_pipeline(&pass.pipeline);
            compute.set_bind_group(0, &pass.bind_group, &[]);
            compute.dispatch_workgroups(x, y, 1);
        }
        encoder.copy_buffer_to_buffer(&pass.output, 0, &pass.staging, 0, pass.output.size());
        self.queue.submit([encoder.finish()]);
        read_words(self.device, &pass.staging)
    }

    /// A pipeline of `source` with an output buffer of `bytes` and its staging twin.
    fn pass(&self, label: &str, source: String, bytes: u64) -> Result<Pass, GpuError> {
        let constants = [(shaders::MOVING_BOX, if self.moving_box { 1.0 } else { 0.0 })];
        let pipeline = pipeline(self.device, label, source, &constants)?;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let (output, staging) = self.buffers(label, bytes);
        let bind_group = self.bind_group(&pipeline, &output);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Wgpu(format!("{label}: {e}")));
        }
        Ok(Pass {
            pipeline,
            bind_group,
            output,
            staging,
        })
    }

    fn buffers(&self, label: &str, bytes: u64) -> (wgpu::Buffer, wgpu::Buffer) {
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        (output, staging)
    }

    /// The task this sampler samples.
    pub fn task(&self) -> &'a Task {
        self.task
    }

    /// The adapter the device was opened on.
    pub fn adapter_info(&self) -> wgpu::AdapterInfo {
        self.device.adapter_info()
    }

    /// Compiles the sampling pipeline and allocates the state table, so that a timed
    /// [`GpuSampler::run`] measures sampling alone.
    pub fn warm_up(&self) -> Result<(), GpuError> {
        self.aggregate_pass().map(|_| ())
    }

    fn aggregate_pass(&self) -> Result<&Pass, GpuError> {
        if let Some(p) = self.aggregate.get() {
            return Ok(p);
        }
        let bytes = (table_words(self.capacity, self.task.sampling.keep) * 4) as u64;
        let pass = self.pass("state table", shaders::aggregate_source(), bytes)?;
        Ok(self.aggregate.get_or_init(|| pass))
    }

    /// Samples `range` in dispatches of at most `batch` samples — host and device memory stay
    /// constant in the range's length — calling `progress(done)` after each.
    pub fn run(
        &self,
        range: SampleRange,
        batch: u64,
        mut progress: impl FnMut(u64),
    ) -> Result<StateHistogram, GpuError> {
        let keep = self.task.sampling.keep;
        let pass = self.aggregate_pass()?;
        let batch = batch.clamp(1, u32::MAX as u64 - 1);
        let mut total = StateHistogram::new(keep);
        let mut start = range.start;
        while start < range.end {
            let count = (range.end - start).min(batch);
            let words = self.dispatch(pass, start, count as u32, true)?;
            total.merge(read_table(&words, self.capacity, keep, start, count)?);
            start += count;
            progress(start - range.start);
        }
        Ok(total)
    }

    /// Every sample's outcome in `range` (at most `u32::MAX` samples): for checks against the CPU.
    pub fn outcomes(&self, range: SampleRange) -> Result<Vec<GpuOutcome>, GpuError> {
        let count = u32::try_from(range.len())
            .map_err(|_| GpuError::Unsupported("too many samples".into()))?;
        let bytes = (count.max(1) as usize * EACH_WORDS * 4) as u64;
        let pass = self.pass("outcomes", shaders::each_source(), bytes)?;
        let words = self.dispatch(&pass, range.start, count, false)?;
        Ok(read_outcomes(&words, count as usize))
    }
}

/// The generator's words for draw `draw` of samples `[base, base + count)` computed on the GPU,
/// with the bits of `unit(w.x)` and `unit_open(w.y)` as f32: for the bit-for-bit check.
pub fn rng_words(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    seed: u32,
    base: u64,
    count: u32,
    draw: u32,
) -> Result<Vec<RngDraw>, GpuError> {
    let pipeline = pipeline(device, "rng_check", shaders::rng_check_source(), &[])?;
    let (x, y, row) = dispatch_shape(count);
    let params = RngParams {
        seed,
        base_lo: base as u32,
        base_hi: (base >> 32) as u32,
        count,
        draw,
        row,
        ..Default::default()
    };
    let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("rng params"),
        contents: bytemuck::bytes_of(&params),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let bytes = (count.max(1) as usize * RNG_CHECK_WORDS * 4) as u64;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("rng words"),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("staging"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("rng"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: binding::RNG_PARAMS,
                resource: uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: binding::RNG_OUTPUT,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &staging, 0, bytes);
    queue.submit([encoder.finish()]);
    let words = read_words(device, &staging)?;
    Ok(words
        .chunks_exact(RNG_CHECK_WORDS)
        .take(count as usize)
        .map(|w| RngDraw {
            words: [w[0], w[1], w[2], w[3]],
            unit_bits: [w[4], w[5]],
        })
        .collect())
}
