//! The controller model closes pilc's loop sample for sample: with the stage (the embedded
//! model), learned theta and the coefficients of `controller.json`, its `i` gives the very
//! trial `pilc::closed_loop::run_closed_loop` gives, bit for bit (same operations, same order).

use fmu_export::model::Model;
use pilc::basis::{self, BasisSet, REST_REL_TOL};
use pilc::closed_loop::run_closed_loop;
use pilc::config::Config;
use pilc::design::Design;
use pilc::plant::{EmbeddedPlant, Plant};
use pilc::reference::Reference;
use pilc::session::ControllerFile;
use pilc_controller::controller::{Controller, Params};

#[test]
fn closes_pilcs_loop_bit_for_bit() {
    let config = Config::case(1).unwrap();
    let design = Design::new(&config.nominal, &config.design).unwrap();
    let c = ControllerFile::of(&design);
    let theta = [12.1, 79.2, 4.2];
    for n in [1, 2, 5, 6] {
        let sig = Reference::builtin(n).unwrap().sample(1e-3, 3000).unwrap();
        let f = basis::feedforward(
            &BasisSet::proposed().columns(&sig, config.x_mu).unwrap(),
            &theta,
        );
        let mut plant = EmbeddedPlant::new(&config.plant).unwrap();
        let want = run_closed_loop(&mut plant, &design, &sig.r, f.clone(), 1.0).unwrap();

        let mut ctrl = Controller::new();
        ctrl.params = Params {
            theta,
            x_mu: config.x_mu,
            rest_speed: REST_REL_TOL * sig.r_dot.iter().fold(0.0_f64, |m, v| m.max(v.abs())),
            ts: c.ts_s,
            b: [c.num[0], c.num[1], c.num[2]],
            a: [c.den[1], c.den[2]],
        };
        ctrl.exit_initialization().unwrap();
        plant.reset().unwrap();
        for (k, f_k) in f.iter().enumerate() {
            let x = plant.outputs().unwrap().x;
            ctrl.inputs.r = sig.r[k];
            ctrl.inputs.r_dot = sig.r_dot[k];
            ctrl.inputs.r_ddot = sig.r_ddot[k];
            ctrl.inputs.x = x;
            assert_eq!(x.to_bits(), want.x[k].to_bits(), "ref{n} sample {k}: x");
            assert_eq!(ctrl.f().to_bits(), f_k.to_bits(), "ref{n} sample {k}: f");
            assert_eq!(
                ctrl.i().to_bits(),
                want.i[k].to_bits(),
                "ref{n} sample {k}: i"
            );
            if k + 1 < sig.len() {
                plant.step(k as f64 * c.ts_s, c.ts_s, ctrl.i()).unwrap();
                ctrl.do_step(c.ts_s).unwrap();
            }
        }
        // Another step length is refused.
        assert!(ctrl.do_step(2e-3).is_err());
    }
}
