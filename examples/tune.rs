use controller_model::Controller;
use model_api::{Model, ModelEnv};
use plant_physics::HydraulicPlant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |k: &str, d: f64| -> f64 {
        args.iter().position(|a| a == k).map(|i| args[i + 1].parse().unwrap()).unwrap_or(d)
    };
    let env = ModelEnv::default();
    let mut c = Controller::new(&env);
    let mut p = HydraulicPlant::new(&env);
    c.params.estimator_on = get("--est", 1.0) > 0.5;
    c.params.kappa = get("--kappa", c.params.kappa);
    c.params.p0 = get("--p0", c.params.p0);
    c.params.lambda_rad_s = get("--lambda", c.params.lambda_rad_s);
    c.params.reset_period_cycles = get("--reset", c.params.reset_period_cycles);
    c.params.kappa_p_per_s = get("--kp", c.params.kappa_p_per_s);
    c.params.estimator_model = get("--model", 1.0) as i32;
    c.initialize(0.0).unwrap();
    p.initialize(0.0).unwrap();
    let h = 1e-3;
    let n = (get("--t", 200.0) / h) as u64;
    let (mut pk, mut vl) = (f64::MIN, f64::MAX);
    let mut worst_range: f64 = 0.0;
    let mut worst_peak: f64 = 0.0;
    let mut worst_k: f64 = 0.0;
    let mut worst_any: f64 = 0.0;
    for k in 0..n {
        let t = k as f64 * h;
        c.y = p.force_n();
        c.mu = p.hydraulic_force_n();
        c.update_outputs();
        p.u = c.control();
        if k > 3000 {
            worst_any = worst_any.max((c.stiffness_estimate() / p.stiffness_n_per_m() - 1.0).abs() * 100.0);
        }
        pk = pk.max(c.y);
        vl = vl.min(c.y);
        if (k + 1) % 1000 == 0 {
            let cyc = (k + 1) / 1000;
            let range_err = ((pk - vl) / 6000.0 - 1.0) * 100.0;
            let peak_err = (pk / 8000.0 - 1.0) * 100.0;
            let kerr = (c.stiffness_estimate() / p.stiffness_n_per_m() - 1.0) * 100.0;
            if cyc > 3 {
                worst_range = worst_range.max(range_err.abs());
                worst_peak = worst_peak.max(peak_err.abs());
                worst_k = worst_k.max(kerr.abs());
            }
            if std::env::var_os("VERBOSE").is_some() && (cyc % 20 == 0 || cyc <= 5) {
                println!("cycle {cyc}: range {range_err:.3}% peak {peak_err:.3}% K {:.3e} Khat {:.3e} ({kerr:.2}%) u {:.2}", p.stiffness_n_per_m(), c.stiffness_estimate(), c.control());
            }
            pk = f64::MIN;
            vl = f64::MAX;
        }
        c.do_step(t, h).unwrap();
        p.do_step(t, h).unwrap();
    }
    println!("worst range {worst_range:.4}% peak {worst_peak:.4}% K at cycle ends {worst_k:.2}% K any sample {worst_any:.2}%");
}
