use mps_core::cases::hydrostatic::HydrostaticConfig;
use mps_core::*;
fn main() {
    let mut p = SolverParams { spacing: 0.01, max_dt: Some(1e-3), ..Default::default() };
    if let Ok(v) = std::env::var("GAMMA") { p.ppe.density_weight = v.parse().unwrap(); }
    if let Ok(v) = std::env::var("BETA") { p.ppe.divergence_weight = v.parse().unwrap(); }
    if std::env::var("STD").is_ok() { p.gradient.kind = mps_core::params::GradientKind::Standard; }
    if std::env::var("NOSHIFT").is_ok() { p.shifting.enabled = false; }
    if std::env::var("NOCOL").is_ok() { p.collision.enabled = false; }
    let cfg = HydrostaticConfig { viscosity: 0.1, ..Default::default() };
    let mut sim = cfg.build::<2>(&p).unwrap();
    for s in 0..1500 {
        let info = sim.step().unwrap();
        if s % 100 == 99 {
            let q = &sim.particles;
            let mut v: Vec<(f64, usize)> = (0..q.len()).filter(|&i| q.kind[i] == Kind::Fluid).map(|i| (q.vel[i][0].hypot(q.vel[i][1]), i)).collect();
            v.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
            print!("t {:.2} ke {:.2e} surf {} |", info.time_s, info.kinetic_energy_j, info.surface_particles);
            for &(sp, i) in v.iter().take(4) { print!(" id{} ({:.3},{:.3}) v({:.3},{:.3}) n{:.2} fs{} p{:.0};", q.id[i], q.pos[i][0], q.pos[i][1], q.vel[i][0], q.vel[i][1], q.number_density[i]/sim.consts.n0, q.free_surface[i] as u8, q.pressure[i]); let _ = sp; }
            println!();
        }
    }
}
