//! Every test that needs a wgpu adapter: the GPU path against the CPU path, on whatever adapter
//! exists (lavapipe in CI). A `harness = false` target run by libtest-mimic
//! (`common::gpu_main`): without an adapter each test is reported ignored, with the reason; with
//! `COMPLY_REQUIRE_GPU=1` a missing adapter fails each one.

// A test function left out of `main`'s list would never run: make that an error.
#![deny(dead_code)]

#[path = "../common/mod.rs"]
mod common;
#[path = "../mesh_support/mod.rs"]
mod mesh_support;

mod mesh;
mod parity;
mod shards;

/// `(name, test)` pairs, named `module::function` as libtest names tests.
macro_rules! gpu_tests {
    ($($module:ident :: $test:ident),* $(,)?) => {
        [$((
            concat!(stringify!($module), "::", stringify!($test)),
            $module::$test as common::GpuTest,
        )),*]
    };
}

fn main() -> std::process::ExitCode {
    common::gpu_main(&gpu_tests![
        parity::a_million_draws_from_the_shader_equal_the_rust_draws_bit_for_bit,
        parity::every_task_classifies_the_same_states_per_sample_as_the_cpu,
        parity::the_gpu_histogram_matches_the_cpu_histogram_for_a_million_samples,
        parity::the_gpu_histogram_does_not_depend_on_batch_size_or_dispatch_shape,
        parity::a_full_state_table_is_an_error_not_a_silent_drop,
        mesh::the_mesh_task_gives_the_box_tasks_states_under_mesh_labels_on_the_gpu,
        mesh::a_decomposed_fixed_mesh_and_a_mesh_peg_sample_alike_on_both_backends,
        mesh::a_fixed_mesh_used_as_its_surface_samples_alike_on_both_backends,
        mesh::a_scene_too_heavy_for_lavapipe_is_refused_there_and_agrees_elsewhere,
        mesh::curved_parts_sample_alike_on_both_backends,
        shards::a_gpu_shard_merges_with_a_cpu_shard_and_the_backends_are_listed,
    ])
}
