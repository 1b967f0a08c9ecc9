//! Time integration: a first-order system y' = f(t, y) and the classical Runge-Kutta method.

/// A first-order ODE system with its own scratch space (so the time loop never allocates).
pub trait System {
    type Scratch;
    fn dim(&self) -> usize;
    fn scratch(&self) -> Self::Scratch;
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Self::Scratch);
    /// Called by the integrator after evaluating f at the start of a step, so observers can
    /// read what was computed there (e.g. contact forces) without another evaluation.
    fn at_step_start(&self, _t: f64, _y: &[f64], _s: &mut Self::Scratch) {}
}

/// One step of an integrator.
pub trait Integrator<S: System> {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64], s: &mut S::Scratch);
}

/// Classical fourth-order Runge-Kutta.
pub struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    pub fn new(n: usize) -> Self {
        Rk4 { k: std::array::from_fn(|_| vec![0.0; n]), tmp: vec![0.0; n] }
    }
}

impl<S: System> Integrator<S> for Rk4 {
    fn step(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64], s: &mut S::Scratch) {
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut self.tmp;
        sys.rhs(t, y, k1, s);
        sys.at_step_start(t, y, s);
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * dt * k1[i];
        }
        sys.rhs(t + 0.5 * dt, tmp, k2, s);
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * dt * k2[i];
        }
        sys.rhs(t + 0.5 * dt, tmp, k3, s);
        for i in 0..y.len() {
            tmp[i] = y[i] + dt * k3[i];
        }
        sys.rhs(t + dt, tmp, k4, s);
        for i in 0..y.len() {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped oscillator, exact solution known.
    struct Osc;
    impl System for Osc {
        type Scratch = ();
        fn dim(&self) -> usize {
            2
        }
        fn scratch(&self) {}
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64], _: &mut ()) {
            dy[0] = y[1];
            dy[1] = -4.0 * y[0] - 0.4 * y[1];
        }
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let exact = |t: f64| {
            let (z, w) = (0.1f64, 2.0f64);
            let wd = w * (1.0 - z * z).sqrt();
            (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin())
        };
        let err = |n: usize| {
            let dt = 2.0 / n as f64;
            let mut y = vec![1.0, 0.0];
            let mut rk = Rk4::new(2);
            for i in 0..n {
                rk.step(&Osc, i as f64 * dt, dt, &mut y, &mut ());
            }
            (y[0] - exact(2.0)).abs()
        };
        let (e1, e2, e3) = (err(20), err(40), err(80));
        let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
        assert!(o1 > 3.8 && o2 > 3.8, "orders {o1} {o2}");
    }
}
