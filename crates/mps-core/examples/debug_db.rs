use mps_core::cases::dambreak::DamBreakConfig;
use mps_core::params::*;
use mps_core::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let id: u32 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(79);
    let mut p = SolverParams { spacing: 0.0025, ..Default::default() };
    if args.iter().any(|a| a == "std") { p.gradient.kind = GradientKind::Standard; }
    if args.iter().any(|a| a == "noshift") { p.shifting.enabled = false; }
    let mut sim = DamBreakConfig::default().build::<2>(&p).unwrap();
    for _ in 0..40 {
        let info = match sim.step() { Ok(i) => i, Err(e) => { println!("{e}"); break } };
        let s = sim.particles.id.iter().position(|&x| x == id).unwrap();
        let q = &sim.particles;
        println!("step {} dt {:.2e} pos {:?} vel {:?} p {:.1} n/n0 {:.3} fs {} ppe {}", info.step, info.dt_s, q.pos[s], q.vel[s], q.pressure[s], q.number_density[s]/sim.consts.n0, q.free_surface[s], info.ppe_iterations);
    }
}
