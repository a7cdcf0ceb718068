use mps_core::cases::hydrostatic::HydrostaticConfig;
use mps_core::*;
fn main() {
    let mut p = SolverParams { spacing: 0.02, ..Default::default() };
    if let Ok(v) = std::env::var("GAMMA") { p.ppe.density_weight = v.parse().unwrap(); }
    if std::env::var("OWN").is_ok() { p.gradient.kind = mps_core::params::GradientKind::Standard; }
    let cfg = HydrostaticConfig { end_time: 1.0, ..Default::default() };
    let mut sim = cfg.build::<3>(&p).unwrap();
    for _ in 0..600 {
        let info = match sim.step() { Ok(i) => i, Err(e) => { println!("{e}"); break } };
        let q = &sim.particles;
        let s = q.id.iter().position(|&x| x == 0).unwrap();
        if info.step % 10 == 0 || info.step > 160 {
            // nearest wall particle pressures
            let mut near: Vec<(f64, usize)> = (0..q.len()).filter(|&j| q.kind[j] != Kind::Fluid).map(|j| (mps_core::vecn::norm(&mps_core::vecn::sub(&q.pos[j], &q.pos[s])), j)).collect();
            near.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
            print!("step {} pos {:.4?} vel {:.3?} p {:.0} n {:.2} fs {} |", info.step, q.pos[s], q.vel[s], q.pressure[s], q.number_density[s] / sim.consts.n0, q.free_surface[s] as u8);
            for &(d, j) in near.iter().take(3) { print!(" w d={:.3} p={:.0} fs={} k={:?};", d, q.pressure[j], q.free_surface[j] as u8, q.kind[j]); }
            println!();
        }
    }
}
