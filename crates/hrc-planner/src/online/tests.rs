//! The online planner's tests (moved out of `online.rs`, which holds the planner itself).

use super::*;
use hrc_model::{Cost, Human, Impedance, InteractionModel, Interp, MatrixSchedule};
use nalgebra::DMatrix;

/// A planar system whose impedance stiffness ramps over `[2, 6]` s (constant before and after).
fn ramped() -> Arc<dyn LtvSystem<6, 2>> {
    let k = |a: f64| DMatrix::from_row_slice(2, 2, &[a, 0.5, 0.0, 0.2]);
    let id = |s: f64| MatrixSchedule::constant(DMatrix::identity(2, 2) * s);
    let model = InteractionModel::new(
        2,
        Impedance {
            M: id(4.0),
            B: id(18.0),
            K: MatrixSchedule::new("K", vec![2.0, 6.0], vec![k(1.0), k(3.0)], Interp::Linear)
                .unwrap(),
        },
        Human {
            Kd: id(10.0),
            Kp: id(2.0),
            ke: id(1.0),
        },
        Cost {
            Q: MatrixSchedule::constant(DMatrix::identity(6, 6)),
            R: id(1.0),
            S: None,
        },
    )
    .unwrap();
    Arc::new(model.system::<6, 2>().unwrap())
}

/// The tick as it was before the per-stage sharing: coefficients and Hamiltonian data built at
/// every stage time, the costate solved at each of the four stages as [`Plan::feedback`] does
/// (`solve_lambda`, not the [`FeedbackLaw`] slot the tick refills in place).
fn reference_tick(
    plan: &Plan<6, 2>,
    sys: &dyn LtvSystem<6, 2>,
    (hint, cursor): (&mut usize, &mut Cursor),
    (t, x, dt): (f64, &SVector<f64, 6>, f64),
    max_condition: f64,
) -> (SVector<f64, 2>, SVector<f64, 6>, TickMode) {
    let crate::Horizon { t0, tf } = plan.horizon();
    let t = t.clamp(t0, tf);
    let t_ref = t + 0.5 * dt;
    let c = [t, t + 0.5 * dt, t + dt].map(|ts| sys.coefficients(ts, t_ref));
    let h = c.each_ref().map(Hamiltonian::new);
    let mut input = |ts: f64, y: &SVector<f64, 6>, mc: f64, h: &Hamiltonian<6, 2>| {
        let fb = (ts < tf)
            .then(|| {
                let (sb, hh) = plan.backward.as_ref()?.eval_t(ts, *hint);
                *hint = hh;
                let check = mc.is_finite();
                let zero = nalgebra::SMatrix::zeros();
                let (lambda, cond) =
                    crate::sweep::solve_lambda(&sb.p, &sb.v, &plan.mask, &zero, y, check)?;
                (!check || cond <= mc).then(|| h.input(y, &lambda))
            })
            .flatten();
        match fb {
            Some(u) => (u, TickMode::Feedback),
            None => (plan.eval(ts, cursor).u, TickMode::OpenLoop),
        }
    };
    let (u, mode) = input(t, x, max_condition, &h[0]);
    let mc = if mode == TickMode::Feedback {
        f64::INFINITY
    } else {
        0.0
    };
    let k = [0, 1, 1, 2];
    let next = hrc_model::rk4::step(
        x,
        dt,
        #[inline(always)]
        |s, y| {
            let us = if s == 0 {
                u
            } else {
                input(t + hrc_model::rk4::STAGE_OFFSETS[s] * dt, y, mc, &h[k[s]]).0
            };
            c[k[s]].A * y + c[k[s]].B * us
        },
    );
    (u, next, mode)
}

/// The shared stage data (Hamiltonians kept while the coefficients keep their bits, one law for
/// the two mid stages, the last stage's law carried to the next tick) give the ticks of the
/// stage-by-stage evaluation bit for bit, through constant and ramped phases, with a free
/// terminal component, across a re-sweep, to past `tf` (open loop).
#[test]
fn shared_stage_data_give_the_stage_by_stage_ticks_bit_for_bit() {
    let sys = ramped();
    let mut free_terminal = vec![false; 6];
    free_terminal[4] = true;
    let problem = LtvProblem {
        system: sys.clone(),
        boundary: Boundary {
            t0: 0.0,
            tf: 8.0,
            x0: nalgebra::DVector::from_vec(vec![-0.5, 1.0, 0.0, 0.0, 0.0, 0.0]),
            xf: nalgebra::DVector::from_vec(vec![0.8, -0.6, 0.0, 0.0, 0.0, 0.0]),
            free_terminal,
        },
    };
    let mut op = OnlinePlanner::new(&problem, &RiccatiSettings::default()).unwrap();
    let mut plan = op.plan().clone();
    let (mut hint, mut cursor) = (0, Cursor::default());
    let dt = 1e-3;
    let mut x = SVector::<f64, 6>::from_column_slice(&[-0.5, 1.0, 0.0, 0.0, 0.0, 0.0]);
    let mut open_loop = 0;
    for k in 0..8_100 {
        let t = k as f64 * dt;
        if k == 4_000 {
            // A re-sweep to a new goal: the next ticks are the new plan's.
            let xf = SVector::<f64, 6>::from_column_slice(&[0.6, -0.4, 0.0, 0.0, 0.0, 0.0]);
            assert!(op.resweep_to(t, &x, &xf).unwrap().is_ok());
            plan = op.plan().clone();
            (hint, cursor) = (0, Cursor::default());
        }
        let tick = op.tick(t, &x, dt);
        let (u, next, mode) = reference_tick(
            &plan,
            &*sys,
            (&mut hint, &mut cursor),
            (t, &x, dt),
            op.max_condition,
        );
        let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(tick.u_plan.as_slice()),
            bits(u.as_slice()),
            "u at t = {t}"
        );
        assert_eq!(
            bits(tick.next.as_slice()),
            bits(next.as_slice()),
            "X at t = {t}"
        );
        assert_eq!(tick.mode, mode, "t = {t}");
        open_loop += (mode == TickMode::OpenLoop) as usize;
        // A small disturbance every 100 ticks, so the law acts on states off the plan.
        x = next;
        if k % 100 == 50 {
            x[4] += 0.01;
        }
    }
    // Measured 193: the 100 ticks from tf on and the last ~0.09 s before it.
    assert!(
        (150..250).contains(&open_loop),
        "{open_loop} open-loop ticks"
    );
}
