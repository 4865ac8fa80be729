//! The per-pixel lane kernel alone (`lighting::LaneShader` with the normalizations the
//! rasterizer does before it), on 8 points per call read from memory: what a shaded run of
//! the visibility buffer costs without the passes around it. With AVX2 where the CPU has
//! it, and with portable lanes (SSE2 here, simd128 in the browser).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{Vec3, vec3};
use shadelab::lanes::{F32s, Isa, LANES, Lanes, Portable, Vec3s};
use shadelab::lighting::{Illumination, LaneShader, Light, Material, Reflection, SurfacePoints};

/// Runs of lanes: `1/w`, `position/w` and `normal/w` as the rasterizer's planes give them.
type Run = [[f32; LANES]; 7];

/// The visible points of a unit sphere 5 units in front of the eye, as a `side` × `side`
/// view of it shows them, in runs of 8 neighbours along a row (lanes outside the disc
/// repeat the run's last point inside): neighbouring pixels are lit alike, as in a frame.
fn runs(side: usize) -> Vec<Run> {
    let mut runs = Vec::new();
    for y in 0..side {
        let v = 1.0 - 2.0 * (y as f32 + 0.5) / side as f32;
        let mut row: Vec<[f32; 7]> = Vec::new();
        for x in 0..side {
            let u = 2.0 * (x as f32 + 0.5) / side as f32 - 1.0;
            let z2 = 1.0 - u * u - v * v;
            if z2 <= 0.0 {
                continue;
            }
            let n = vec3(u, v, z2.sqrt());
            let p = n - 5.0 * Vec3::Z;
            let w = 1.0 / -p.z;
            row.push([w, p.x * w, p.y * w, p.z * w, n.x * w, n.y * w, n.z * w]);
        }
        for chunk in row.chunks(LANES) {
            let mut run = [[0.0; LANES]; 7];
            for k in 0..LANES {
                let point = chunk[k.min(chunk.len() - 1)];
                for (plane, value) in run.iter_mut().zip(point) {
                    plane[k] = value;
                }
            }
            runs.push(run);
        }
    }
    runs
}

#[inline(always)]
fn unit<S: Isa>(v: Vec3s<S>) -> Vec3s<S> {
    v.scale(v.x.isa().f(1.0) / v.dot(v).sqrt())
}

/// Shades every run, returning a checksum of the red channel.
#[inline(always)]
fn shade_runs<S: Isa>(isa: S, shader: &LaneShader, runs: &[Run]) -> f32 {
    let mut sum = isa.f(0.0);
    for run in runs {
        let v: [F32s<S>; 7] = [0, 1, 2, 3, 4, 5, 6].map(|i| isa.f_array(run[i]));
        let position_w = Vec3s {
            x: v[1],
            y: v[2],
            z: v[3],
        };
        let normal = unit(Vec3s {
            x: v[4],
            y: v[5],
            z: v[6],
        });
        let lit = shader.shade(&SurfacePoints {
            position_w,
            inv_w: v[0],
            normal,
            to_viewer: unit(-position_w),
        });
        sum = sum + lit.x;
    }
    sum.to_array().iter().sum()
}

struct Kernel<'a> {
    shader: &'a LaneShader,
    runs: &'a [Run],
}

impl shadelab::lanes::Kernel for Kernel<'_> {
    type Output = f32;
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) -> f32 {
        shade_runs(isa, self.shader, self.runs)
    }
}

fn benches(c: &mut Criterion) {
    let gold = Material::preset("gold").expect("preset");
    let lights = [
        Light::ambient(vec3(0.2, 0.2, 0.2)),
        Light::point(vec3(3.0, 3.0, 0.0)),
    ];
    let runs = runs(256);
    let mut group = c.benchmark_group("kernel");
    group.throughput(Throughput::Elements((runs.len() * LANES) as u64));
    for (name, reflection) in [
        ("phong", Reflection::Phong),
        ("blinn", Reflection::BlinnPhong),
    ] {
        let shader = LaneShader::new(&gold, &lights, Illumination::Phong(reflection));
        #[cfg(target_arch = "x86_64")]
        if let Some(isa) = shadelab::lanes::Avx2::detect() {
            group.bench_function(format!("{name}/avx2"), |b| {
                b.iter(|| {
                    isa.run(Kernel {
                        shader: &shader,
                        runs: &runs,
                    })
                })
            });
        }
        group.bench_function(format!("{name}/portable"), |b| {
            b.iter(|| shade_runs(Portable, &shader, &runs))
        });
    }
    group.finish();
}

criterion_group!(kernel, benches);
criterion_main!(kernel);
