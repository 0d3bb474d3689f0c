use splashdown::{Case, Simulation};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let relax: usize = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0);
    let damp: f64 = std::env::args()
        .nth(3)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.02);
    let case = Case::load(std::path::Path::new(&path)).unwrap();
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    for s in 0..relax {
        sim.step().unwrap();
        for v in sim
            .particles
            .vel
            .iter_mut()
            .zip(&sim.particles.kind)
            .filter(|(_, k)| k.is_fluid())
        {
            *v.0 *= 1.0 - damp;
        }
        if s % 1000 == 0 {
            println!("relax {s} vmax {:.5}", sim.max_fluid_speed());
        }
    }
    for v in sim
        .particles
        .vel
        .iter_mut()
        .zip(&sim.particles.kind)
        .filter(|(_, k)| k.is_fluid())
    {
        *v.0 *= 0.0;
    }
    sim.time = 0.0;
    let mut vm: f64 = 0.0;
    let mut s = 0;
    while sim.time < 2.0 {
        sim.step().unwrap();
        s += 1;
        if s % 50 == 0 {
            vm = vm.max(sim.max_fluid_speed());
        }
        if s % 4000 == 0 {
            let p = &sim.particles;
            let mut worst = (0.0f64, 0usize);
            for i in 0..p.len() {
                if p.kind[i].is_fluid() {
                    let v = p.vel[i].norm();
                    if v > worst.0 {
                        worst = (v, i);
                    }
                }
            }
            let i = worst.1;
            println!("split {} step {s} t {:.4} vmax {:.4} (max so far {vm:.4}) at {:?} level {} h {:.4}", sim.split_particles, sim.time, worst.0, p.pos[i].as_slice(), p.level[i], p.h[i]);
        }
    }
}
