use mps_core::cases::hydrostatic::HydrostaticConfig;
use mps_core::params::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let id: u32 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(25);
    let mut p = SolverParams { spacing: 0.01, ..Default::default() };
    if let Ok(v) = std::env::var("MAXDT") { p.max_dt = Some(v.parse().unwrap()); }
    if let Ok(v) = std::env::var("GAMMA") { p.ppe.density_weight = v.parse().unwrap(); }
    let steps: usize = std::env::var("STEPS").map(|v| v.parse().unwrap()).unwrap_or(200);
    if args.iter().any(|a| a == "std") { p.gradient.kind = GradientKind::Standard; }
    if args.iter().any(|a| a == "stdlap") { p.ppe.laplacian = LaplacianKind::Standard; }
    if args.iter().any(|a| a == "noshift") { p.shifting.enabled = false; }
    if let Ok(v) = std::env::var("RELAP") { p.re_lap_factor = Some(v.parse().unwrap()); }
    if args.iter().any(|a| a == "own") { p.gradient.reference = GradientReference::Own; }
    if args.iter().any(|a| a == "gam") { p.ppe.density_weight = 0.2; }
    let mut sim = HydrostaticConfig::default().build::<2>(&p).unwrap();
    for _ in 0..steps {
        let info = match sim.step() { Ok(i) => i, Err(e) => { println!("{e}"); break } };
        let s = sim.particles.id.iter().position(|&x| x == id).unwrap();
        let q = &sim.particles;
        // bottom-centre particle pressure
        let (mi, _) = (0..q.len()).filter(|&i| q.kind[i]==mps_core::Kind::Fluid).map(|i| (i, q.vel[i][0].hypot(q.vel[i][1]))).fold((0,0.0),|a,b| if b.1>a.1 {b} else {a}); println!("   max-speed particle id {} pos {:.4?} vel {:.3?} n/n0 {:.3} fs {} p {:.1}", q.id[mi], q.pos[mi], q.vel[mi], q.number_density[mi]/sim.consts.n0, q.free_surface[mi], q.pressure[mi]);
        let b = sim.particles.id.iter().position(|&x| x == 10).unwrap();
        if info.step % (steps as u64/20) == 0 || info.step < 5 { println!("step {} t {:.3} dt {:.2e} ke {:.2e} vmax {:.3} | id{id} pos {:.4?} vel {:.3?} p {:.1} n/n0 {:.3} fs {} | bottom p {:.1} (exact {:.1}) ppe {} surf {}", info.step, info.time_s, info.dt_s, info.kinetic_energy_j, info.max_speed_m_s, q.pos[s], q.vel[s], q.pressure[s], q.number_density[s]/sim.consts.n0, q.free_surface[s], q.pressure[b], 1000.0*9.81*(0.395-q.pos[b][1]), info.ppe_iterations, info.surface_particles); }
    }
}
