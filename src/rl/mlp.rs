//! A multilayer perceptron with tanh hidden layers and a linear head, forward and backward by
//! hand. Rows are samples: a layer maps x (batch x n_in) to y = x W + b, W (n_in x n_out).
//!
//! The parameters are not owned here: each function takes the network's slice of one flat f64
//! vector (layer by layer: W row-major, then b). One flat vector makes the optimiser, the global
//! gradient norm, checkpoints and finite-difference checks one loop each.

use super::init::orthogonal;
use super::rng::Rng;
use crate::lanes::gemm;
use ndarray::{Array2, ArrayView1, ArrayView2, ArrayViewMut1, ArrayViewMut2, Axis};
use serde::{Deserialize, Serialize};

/// A dense layer y = x W + b.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Linear {
    pub n_in: usize,
    pub n_out: usize,
}

impl Linear {
    pub fn n_params(&self) -> usize {
        self.n_in * self.n_out + self.n_out
    }

    /// (W, b) as views of the layer's parameter slice.
    pub fn split<'a>(&self, p: &'a [f64]) -> (ArrayView2<'a, f64>, ArrayView1<'a, f64>) {
        let (w, b) = p[..self.n_params()].split_at(self.n_in * self.n_out);
        (ArrayView2::from_shape((self.n_in, self.n_out), w).unwrap(), ArrayView1::from(b))
    }

    fn split_mut<'a>(&self, p: &'a mut [f64]) -> (ArrayViewMut2<'a, f64>, ArrayViewMut1<'a, f64>) {
        let n = self.n_params();
        let (w, b) = p[..n].split_at_mut(self.n_in * self.n_out);
        (ArrayViewMut2::from_shape((self.n_in, self.n_out), w).unwrap(), ArrayViewMut1::from(b))
    }

    /// y = x W + b: the product in the fixed order of [`crate::lanes::gemm`], then + b.
    pub fn forward(&self, p: &[f64], x: ArrayView2<f64>) -> Array2<f64> {
        let (w, b) = self.split(p);
        let x = x.as_standard_layout();
        let m = x.nrows();
        let mut y = Array2::zeros((m, self.n_out));
        gemm::matmul(slice(&x), slice(&w), y.as_slice_mut().unwrap(), m, self.n_in, self.n_out);
        y += &b;
        y
    }

    /// Given dL/dy, ADDS dL/dW = x^T dy and dL/db = sum over rows of dy to `grad` (the layer's
    /// gradient slice) and returns dL/dx = dy W^T when `want_dx`.
    pub fn backward(
        &self,
        p: &[f64],
        x: ArrayView2<f64>,
        dy: ArrayView2<f64>,
        grad: &mut [f64],
        want_dx: bool,
    ) -> Option<Array2<f64>> {
        let (x, dy) = (x.as_standard_layout(), dy.as_standard_layout());
        let m = x.nrows();
        let (mut gw, mut gb) = self.split_mut(grad);
        gemm::matmul_tn_add(slice(&x), slice(&dy), gw.as_slice_mut().unwrap(), m, self.n_in, self.n_out);
        gb += &dy.sum_axis(Axis(0));
        want_dx.then(|| {
            let wt = self.split(p).0.t().as_standard_layout().into_owned();
            let mut dx = Array2::zeros((m, self.n_in));
            gemm::matmul(slice(&dy), slice(&wt), dx.as_slice_mut().unwrap(), m, self.n_out, self.n_in);
            dx
        })
    }
}

/// The row-major values of a standard-layout array.
fn slice<'a>(a: &'a ndarray::ArrayBase<impl ndarray::Data<Elem = f64>, ndarray::Ix2>) -> &'a [f64] {
    a.as_slice().expect("standard layout")
}

/// h = tanh(z), elementwise and correctly rounded (the same bits on every platform; the lane
/// tanh of [`crate::lanes::tanh`], the bits of CORE-MATH's `cr_tanh`).
pub fn tanh_forward(z: &Array2<f64>) -> Array2<f64> {
    let z = z.as_standard_layout();
    let mut h = Array2::zeros(z.raw_dim());
    crate::lanes::tanh::tanh_into(slice(&z), h.as_slice_mut().unwrap());
    h
}

/// dL/dz = dL/dh (1 - h^2), from the layer's OUTPUT h = tanh(z).
pub fn tanh_backward(h: &Array2<f64>, dh: &Array2<f64>) -> Array2<f64> {
    let mut dz = dh.clone();
    dz.zip_mut_with(h, |d, &hv| *d *= 1.0 - hv * hv);
    dz
}

/// Linear layers of the given widths, tanh after every layer but the last.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mlp {
    pub layers: Vec<Linear>,
}

/// The activations of one forward pass, kept for the backward pass:
/// `acts[0]` is the input, `acts[i + 1]` the output of layer i (after tanh for hidden layers).
#[derive(Clone, Debug)]
pub struct MlpTrace {
    pub acts: Vec<Array2<f64>>,
}

impl MlpTrace {
    pub fn output(&self) -> &Array2<f64> {
        self.acts.last().unwrap()
    }
}

impl Mlp {
    /// `sizes` = [n_in, hidden..., n_out] (at least two entries).
    pub fn new(sizes: &[usize]) -> Self {
        assert!(sizes.len() >= 2, "an MLP needs input and output sizes");
        Self { layers: sizes.windows(2).map(|w| Linear { n_in: w[0], n_out: w[1] }).collect() }
    }

    pub fn n_in(&self) -> usize {
        self.layers[0].n_in
    }

    pub fn n_out(&self) -> usize {
        self.layers.last().unwrap().n_out
    }

    pub fn n_params(&self) -> usize {
        self.layers.iter().map(Linear::n_params).sum()
    }

    /// Start of each layer's slice in the network's parameter slice.
    fn offsets(&self) -> impl Iterator<Item = (usize, &Linear)> {
        self.layers.iter().scan(0, |off, l| {
            let start = *off;
            *off += l.n_params();
            Some((start, l))
        })
    }

    /// Stable-Baselines3 initial parameters: orthogonal W with `hidden_gain` on hidden layers and
    /// `head_gain` on the last, zero biases.
    pub fn init(&self, hidden_gain: f64, head_gain: f64, rng: &mut Rng) -> Vec<f64> {
        let mut p = Vec::with_capacity(self.n_params());
        for (i, l) in self.layers.iter().enumerate() {
            let gain = if i + 1 == self.layers.len() { head_gain } else { hidden_gain };
            // PyTorch's weight is (n_out, n_in); draw it that way and store its transpose.
            let w_torch = orthogonal(l.n_out, l.n_in, gain, rng);
            p.extend(w_torch.t().iter());
            p.extend(std::iter::repeat_n(0.0, l.n_out));
        }
        p
    }

    /// The output for a batch of inputs.
    pub fn forward(&self, p: &[f64], x: ArrayView2<f64>) -> Array2<f64> {
        let last = self.layers.len() - 1;
        let mut h = x.to_owned();
        for (i, (off, l)) in self.offsets().enumerate() {
            let z = l.forward(&p[off..], h.view());
            h = if i < last { tanh_forward(&z) } else { z };
        }
        h
    }

    /// Forward pass keeping every activation.
    pub fn forward_trace(&self, p: &[f64], x: ArrayView2<f64>) -> MlpTrace {
        let last = self.layers.len() - 1;
        let mut acts = Vec::with_capacity(self.layers.len() + 1);
        acts.push(x.to_owned());
        for (i, (off, l)) in self.offsets().enumerate() {
            let z = l.forward(&p[off..], acts[i].view());
            acts.push(if i < last { tanh_forward(&z) } else { z });
        }
        MlpTrace { acts }
    }

    /// Back-propagates dL/d(output): ADDS dL/dparams to `grad` (the network's gradient slice) and
    /// returns dL/d(input) when `want_dx`.
    pub fn backward(
        &self,
        p: &[f64],
        trace: &MlpTrace,
        d_out: &Array2<f64>,
        grad: &mut [f64],
        want_dx: bool,
    ) -> Option<Array2<f64>> {
        let offsets: Vec<(usize, &Linear)> = self.offsets().collect();
        let last = self.layers.len() - 1;
        let mut d = d_out.clone();
        for i in (0..self.layers.len()).rev() {
            let (off, l) = offsets[i];
            if i < last {
                d = tanh_backward(&trace.acts[i + 1], &d);
            }
            let need = i > 0 || want_dx;
            match l.backward(&p[off..], trace.acts[i].view(), d.view(), &mut grad[off..], need) {
                Some(dx) => d = dx,
                None => return None,
            }
        }
        Some(d)
    }
}

/// Values of one network input row (for single observations).
pub fn row(x: &[f64]) -> ArrayView2<'_, f64> {
    ArrayView2::from_shape((1, x.len()), x).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    type Forward<'a> = dyn Fn(&[f64], ArrayView2<f64>) -> Array2<f64> + 'a;

    /// L = sum(c .* f(p, x)) for fixed random c: its gradient is the backward pass of d_out = c.
    fn objective(f: &Forward, p: &[f64], x: &Array2<f64>, c: &Array2<f64>) -> f64 {
        (f(p, x.view()) * c).sum()
    }

    fn random(rows: usize, cols: usize, rng: &mut Rng) -> Array2<f64> {
        Array2::from_shape_simple_fn((rows, cols), || rng.normal())
    }

    /// Central differences, step 1e-6; relative error against max(|a|, |n|, 1e-6).
    fn check(analytic: &[f64], numeric: &[f64], tol: f64) {
        for (i, (a, n)) in analytic.iter().zip(numeric).enumerate() {
            let rel = (a - n).abs() / a.abs().max(n.abs()).max(1e-6);
            assert!(rel < tol, "entry {i}: analytic {a} numeric {n} rel {rel}");
        }
    }

    fn numeric_grad(g: &dyn Fn(&[f64]) -> f64, p: &[f64]) -> Vec<f64> {
        let h = 1e-6;
        (0..p.len())
            .map(|i| {
                let mut q = p.to_vec();
                q[i] += h;
                let up = g(&q);
                q[i] -= 2.0 * h;
                (up - g(&q)) / (2.0 * h)
            })
            .collect()
    }

    #[test]
    fn linear_layer_gradients() {
        let mut rng = Rng::new(11);
        let l = Linear { n_in: 3, n_out: 4 };
        let p: Vec<f64> = (0..l.n_params()).map(|_| rng.normal()).collect();
        let x = random(5, 3, &mut rng);
        let c = random(5, 4, &mut rng);
        let f = |p: &[f64], x: ArrayView2<f64>| l.forward(p, x);
        let mut grad = vec![0.0; l.n_params()];
        let dx = l.backward(&p, x.view(), c.view(), &mut grad, true).unwrap();
        check(&grad, &numeric_grad(&|q| objective(&f, q, &x, &c), &p), 1e-7);
        // dL/dx by differences over the input entries.
        let xs: Vec<f64> = x.iter().copied().collect();
        let gx = numeric_grad(&|q| objective(&f, &p, &Array2::from_shape_vec((5, 3), q.to_vec()).unwrap(), &c), &xs);
        check(dx.as_slice().unwrap(), &gx, 1e-7);
    }

    #[test]
    fn tanh_layer_gradient() {
        let mut rng = Rng::new(12);
        let z = random(4, 3, &mut rng);
        let c = random(4, 3, &mut rng);
        let h = tanh_forward(&z);
        let dz = tanh_backward(&h, &c);
        let zs: Vec<f64> = z.iter().copied().collect();
        let g = |q: &[f64]| (tanh_forward(&Array2::from_shape_vec((4, 3), q.to_vec()).unwrap()) * &c).sum();
        check(dz.as_slice().unwrap(), &numeric_grad(&g, &zs), 1e-7);
    }

    #[test]
    fn mlp_gradients_params_and_input() {
        let mut rng = Rng::new(13);
        let net = Mlp::new(&[4, 6, 5, 3]);
        // Larger than the SB3 init so every layer matters in the check.
        let p: Vec<f64> = (0..net.n_params()).map(|_| 0.5 * rng.normal()).collect();
        let x = random(7, 4, &mut rng);
        let c = random(7, 3, &mut rng);
        let f = |p: &[f64], x: ArrayView2<f64>| net.forward(p, x);
        let trace = net.forward_trace(&p, x.view());
        assert_eq!(trace.output(), &net.forward(&p, x.view()));
        let mut grad = vec![0.0; net.n_params()];
        let dx = net.backward(&p, &trace, &c, &mut grad, true).unwrap();
        check(&grad, &numeric_grad(&|q| objective(&f, q, &x, &c), &p), 1e-6);
        let xs: Vec<f64> = x.iter().copied().collect();
        let gx = numeric_grad(&|q| objective(&f, &p, &Array2::from_shape_vec((7, 4), q.to_vec()).unwrap(), &c), &xs);
        check(dx.as_slice().unwrap(), &gx, 1e-6);
    }

    #[test]
    fn backward_accumulates() {
        let mut rng = Rng::new(14);
        let net = Mlp::new(&[2, 3, 1]);
        let p: Vec<f64> = (0..net.n_params()).map(|_| rng.normal()).collect();
        let x = random(3, 2, &mut rng);
        let c = random(3, 1, &mut rng);
        let t = net.forward_trace(&p, x.view());
        let mut once = vec![0.0; net.n_params()];
        net.backward(&p, &t, &c, &mut once, false);
        let mut twice = vec![0.0; net.n_params()];
        net.backward(&p, &t, &c, &mut twice, false);
        net.backward(&p, &t, &c, &mut twice, false);
        for (a, b) in once.iter().zip(&twice) {
            assert!((2.0 * a - b).abs() < 1e-14);
        }
    }

    #[test]
    fn sb3_init_gains_and_zero_biases() {
        let net = Mlp::new(&[4, 64, 64, 2]);
        let p = net.init(2f64.sqrt(), 0.01, &mut Rng::new(0));
        assert_eq!(p.len(), net.n_params());
        let mut off = 0;
        for (i, l) in net.layers.iter().enumerate() {
            let (w, b) = l.split(&p[off..]);
            assert!(b.iter().all(|&v| v == 0.0));
            let gain: f64 = if i == 2 { 0.01 } else { 2f64.sqrt() };
            // The smaller Gram matrix is gain^2 I.
            let g = if l.n_in >= l.n_out { w.t().dot(&w) } else { w.dot(&w.t()) };
            for ((r, c), v) in g.indexed_iter() {
                let want = if r == c { gain * gain } else { 0.0 };
                assert!((v - want).abs() < 1e-12);
            }
            off += l.n_params();
        }
    }
}
