//! Spatial (6D) algebra in Featherstone / Pinocchio form.
//!
//! All 6D vectors are stored as two [`Vector3`]s with the **linear part first**, exactly like
//! Pinocchio: a [`Motion`] is `(v, ω)` (linear velocity of the point at the frame origin, angular
//! velocity), a [`Force`] is `(f, n)` (force, moment about the frame origin). When written as a
//! 6-vector or 6×6 matrix (Jacobians, articulated inertias) the order is `[linear; angular]`.
//!
//! An [`Se3`] `ᴬM_B = (R, p)` maps coordinates of frame B into frame A: `x_A = R x_B + p`.
//! [`Se3::act_motion`] takes a motion expressed in B to A, [`Se3::act_inv_motion`] the reverse.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Skew-symmetric cross-product matrix `[a]×` so that `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A spatial motion vector (twist or spatial acceleration) `(v, ω)`, units m/s and rad/s
/// (or m/s², rad/s²), expressed in some frame at that frame's origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Linear part `v` (velocity of the point coinciding with the frame origin).
    pub lin: Vector3<f64>,
    /// Angular part `ω`.
    pub ang: Vector3<f64>,
}

/// A spatial force vector (wrench) `(f, n)`, units N and N·m, moment about the frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Linear part: the force `f` (N).
    pub lin: Vector3<f64>,
    /// Angular part: the moment `n` about the frame origin (N·m).
    pub ang: Vector3<f64>,
}

/// The methods [`Motion`] and [`Force`] share, both being a pair `(lin, ang)` of [`Vector3`]s,
/// `[lin; ang]` as a 6-vector: `zero`, `new`, `scale`, `add`, `to_vector`, `from_vector`.
/// Arguments: the type's name in the docs, its parts, and its 6-vector.
macro_rules! pair_methods {
    ($what:literal, $parts:literal, $six:literal) => {
        #[doc = concat!("The zero ", $what, ".")]
        #[inline]
        pub fn zero() -> Self {
            Self::default()
        }
        #[doc = concat!("Builds a ", $what, " from ", $parts, " parts.")]
        #[inline]
        pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
            Self { lin, ang }
        }
        /// Scales by `s`.
        #[inline]
        pub fn scale(&self, s: f64) -> Self {
            Self::new(self.lin * s, self.ang * s)
        }
        /// Sum `self + o`.
        #[inline]
        pub fn add(&self, o: &Self) -> Self {
            Self::new(self.lin + o.lin, self.ang + o.ang)
        }
        #[doc = concat!("As a 6-vector `", $six, "`.")]
        #[inline]
        pub fn to_vector(&self) -> Vector6<f64> {
            Vector6::new(
                self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
            )
        }
        #[doc = concat!("From a 6-vector `", $six, "`.")]
        #[inline]
        pub fn from_vector(v: &Vector6<f64>) -> Self {
            Self::new(
                Vector3::new(v[0], v[1], v[2]),
                Vector3::new(v[3], v[4], v[5]),
            )
        }
    };
}

impl Motion {
    pair_methods!("motion", "linear and angular", "[v; ω]");
    /// Spatial cross product of motions `m₁ × m₂ = (ω₁×v₂ + v₁×ω₂, ω₁×ω₂)`.
    #[inline]
    pub fn cross(&self, o: &Motion) -> Motion {
        Motion::new(
            self.ang.cross(&o.lin) + self.lin.cross(&o.ang),
            self.ang.cross(&o.ang),
        )
    }
    /// Dual cross product `m ×* f = (ω×f, ω×n + v×f)`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force::new(
            self.ang.cross(&f.lin),
            self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        )
    }
    /// Power pairing `m · f = v·f + ω·n` (W).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
    /// The 6×6 matrix of `m ×` acting on motions (`[v;ω]` order).
    pub fn cross_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let w = skew(&self.ang);
        let v = skew(&self.lin);
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&v);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        x
    }
}

impl Force {
    pair_methods!("force", "force and moment", "[f; n]");
    /// Difference `self − o`.
    #[inline]
    pub fn sub(&self, o: &Force) -> Self {
        Self::new(self.lin - o.lin, self.ang - o.ang)
    }
}

/// A rigid transform `ᴬM_B = (R, p)`: `x_A = R x_B + p`, `R` a rotation matrix, `p` in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3 {
    /// Rotation `R` (columns: B's axes in A).
    pub rot: Matrix3<f64>,
    /// Translation `p`: B's origin in A (m).
    pub trans: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// Identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }
    /// From rotation and translation.
    #[inline]
    pub fn new(rot: Matrix3<f64>, trans: Vector3<f64>) -> Self {
        Self { rot, trans }
    }
    /// From URDF `xyz` (m) and `rpy` (rad, fixed-axis X-Y-Z: `R = R_z(y) R_y(p) R_x(r)`).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self::new(*r.matrix(), Vector3::new(xyz[0], xyz[1], xyz[2]))
    }
    /// Composition `ᴬM_C = ᴬM_B · ᴮM_C`.
    #[inline]
    pub fn compose(&self, o: &Se3) -> Se3 {
        // Bit for bit `self.rot * o.rot` and `self.rot * o.trans + self.trans` (crate::col3).
        Se3::new(
            crate::col3::mat3_mul(&self.rot, &o.rot),
            crate::col3::mat3_vec_add(&self.rot, &o.trans, &self.trans),
        )
    }
    /// Inverse `ᴮM_A`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3::new(rt, -(rt * self.trans))
    }
    /// Transforms a point: `R x + p`.
    #[inline]
    pub fn act_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rot * x + self.trans
    }
    /// Motion from B to A: `ω_A = R ω`, `v_A = R v + p × R ω`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rot * m.ang;
        Motion::new(self.rot * m.lin + self.trans.cross(&w), w)
    }
    /// Motion from A to B: `ω_B = Rᵀ ω`, `v_B = Rᵀ (v − p × ω)`.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rot.transpose();
        Motion::new(rt * (m.lin - self.trans.cross(&m.ang)), rt * m.ang)
    }
    /// Force from B to A: `f_A = R f`, `n_A = R n + p × R f`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let fl = self.rot * f.lin;
        Force::new(fl, self.rot * f.ang + self.trans.cross(&fl))
    }
    /// Force from A to B: `f_B = Rᵀ f`, `n_B = Rᵀ (n − p × f)`.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        let rt = self.rot.transpose();
        Force::new(rt * f.lin, rt * (f.ang - self.trans.cross(&f.lin)))
    }
    /// 6×6 force-transform matrix `X* = [[R, 0], [[p]× R, R]]` (B → A, `[f; n]` order).
    /// The motion transform A → B is its transpose.
    pub fn force_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.trans) * self.rot));
        x
    }
}

/// Rigid-body spatial inertia: mass `m` (kg), centre of mass `c` (m, in the body frame) and
/// rotational inertia `I_c` about the centre of mass (kg·m², body axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass `m` (kg).
    pub mass: f64,
    /// Centre of mass `c` in the body frame (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body axes (kg·m²), symmetric.
    pub inertia: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The zero inertia (massless body).
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }
    /// From mass (kg), centre of mass (m) and inertia about the COM (kg·m²).
    pub fn new(mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self { mass, com, inertia }
    }
    /// The origin form ([`InertiaO`]) of this inertia expressed in frame A of `x = ᴬM_B = (R, p)`
    /// (self in B): `c' = R c + p`, `I_c' = R I_c Rᵀ`, `I_O' = I_c' + m (‖c'‖² 1 − c' c'ᵀ)`.
    #[inline(always)]
    pub fn to_origin_form_in(&self, x: &Se3) -> InertiaO {
        // The scalar form's numbers (`to_origin_form_scalar`), in column-lane form.
        let (mc, io) =
            crate::col3::origin_form(&x.rot, &x.trans, &self.com, self.mass, &self.inertia);
        InertiaO {
            mass: self.mass,
            mc,
            io,
        }
    }
    /// Momentum `h = I m`: `h_lin = m (v − c × ω)`, `h_ang = I_c ω + c × h_lin`.
    #[inline]
    pub fn apply(&self, m: &Motion) -> Force {
        let lin = (m.lin - self.com.cross(&m.ang)) * self.mass;
        Force::new(lin, self.inertia * m.ang + self.com.cross(&lin))
    }
    /// Expresses the inertia in the parent frame A of the transform `ᴬM_B` (B is the body frame).
    #[inline]
    pub fn transformed(&self, x: &Se3) -> Inertia {
        Inertia::new(
            self.mass,
            x.act_point(&self.com),
            x.rot * self.inertia * x.rot.transpose(),
        )
    }
    /// Sum of two inertias expressed in the same frame (parallel-axis theorem).
    pub fn add(&self, o: &Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia::new(0.0, Vector3::zeros(), self.inertia + o.inertia);
        }
        let c = (self.com * self.mass + o.com * o.mass) / m;
        let d1 = self.com - c;
        let d2 = o.com - c;
        let pa = |d: &Vector3<f64>, mm: f64| {
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mm
        };
        Inertia::new(
            m,
            c,
            self.inertia + o.inertia + pa(&d1, self.mass) + pa(&d2, o.mass),
        )
    }
    /// The 6×6 spatial inertia matrix in `[v; ω]` / `[f; n]` order:
    /// `[[m 1, −m [c]×], [m [c]×, I_c − m [c]×[c]×]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let cx = skew(&self.com) * self.mass;
        x.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx));
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&cx);
        x.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.inertia - cx * skew(&self.com)));
        x
    }
}

/// Spatial inertia in the linear parameterisation `(m, m c, I_O)` with `I_O` the rotational inertia
/// about the frame origin; sums of these are plain sums (used for world-frame composite inertias).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InertiaO {
    /// Mass `m` (kg).
    pub mass: f64,
    /// First moment `m c` (kg·m).
    pub mc: Vector3<f64>,
    /// Rotational inertia about the origin `I_c − m [c]×[c]×` (kg·m²).
    pub io: Matrix3<f64>,
}

impl InertiaO {
    /// Sum.
    #[inline]
    pub fn add(&self, o: &InertiaO) -> Self {
        Self {
            mass: self.mass + o.mass,
            mc: self.mc + o.mc,
            io: self.io + o.io,
        }
    }
    /// Momentum `h = I m`: `h_lin = m v − (m c) × ω`, `h_ang = I_O ω + (m c) × v`.
    #[inline]
    pub fn apply(&self, m: &Motion) -> Force {
        Force::new(
            m.lin * self.mass - self.mc.cross(&m.ang),
            self.io * m.ang + self.mc.cross(&m.lin),
        )
    }
    /// 6×6 matrix `[[m 1, −[mc]×], [[mc]×, I_O]]`.
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let cx = skew(&self.mc);
        x.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx));
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&cx);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.io);
        x
    }
}

/// A symmetric 6×6 spatial inertia (rigid or articulated) stored as 3×3 blocks in `[v; ω]` /
/// `[f; n]` order: `[[a, b], [bᵀ, d]]` with `a`, `d` symmetric. Rigid body: `a = m 1`,
/// `b = −m [c]×`, `d = I_c − m [c]×[c]×`. The articulated-body algorithm keeps its inertias in this
/// form (apply, rank-one downdate and sums on 3×3 blocks instead of dense 6×6 products).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sym6 {
    pub a: Matrix3<f64>,
    pub b: Matrix3<f64>,
    pub d: Matrix3<f64>,
}

impl Default for Sym6 {
    fn default() -> Self {
        Self {
            a: Matrix3::zeros(),
            b: Matrix3::zeros(),
            d: Matrix3::zeros(),
        }
    }
}

/// The scalar form of [`Inertia::to_origin_form_in`] (the reference of its lane form).
#[cfg(test)]
pub(crate) fn to_origin_form_scalar(this: &Inertia, x: &Se3) -> InertiaO {
    let c = x.rot * this.com + x.trans;
    let m = this.mass;
    let mut io = sym_sandwich_scalar(&x.rot, &this.inertia);
    let c2 = c.norm_squared();
    for i in 0..3 {
        io[(i, i)] += m * c2;
        for j in 0..3 {
            io[(i, j)] -= m * c[i] * c[j];
        }
    }
    InertiaO {
        mass: m,
        mc: c * m,
        io,
    }
}

/// `R M Rᵀ` for a symmetric `M` (only the upper triangle of the product is computed): the scalar
/// reference of `crate::col3::sym_sandwich`.
#[cfg(test)]
pub(crate) fn sym_sandwich_scalar(r: &Matrix3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    let t = r * m;
    let mut o = Matrix3::zeros();
    for i in 0..3 {
        for j in i..3 {
            let v = t[(i, 0)] * r[(j, 0)] + t[(i, 1)] * r[(j, 1)] + t[(i, 2)] * r[(j, 2)];
            o[(i, j)] = v;
            o[(j, i)] = v;
        }
    }
    o
}

impl Sym6 {
    /// The blocks of a rigid body's spatial inertia (same matrix as [`Inertia::matrix`]).
    #[cfg(test)]
    pub fn from_inertia(i: &Inertia) -> Self {
        let cx = skew(&i.com) * i.mass;
        Self {
            a: Matrix3::identity() * i.mass,
            b: -cx,
            d: i.inertia - cx * skew(&i.com),
        }
    }

    /// The blocks of an origin-form inertia: `a = m 1`, `b = −[mc]×`, `d = I_O`.
    #[inline(always)]
    pub fn from_inertia_o(i: &InertiaO) -> Self {
        Self {
            a: Matrix3::from_diagonal_element(i.mass),
            b: -skew(&i.mc),
            d: i.io,
        }
    }

    /// `I m` for a motion `m`.
    #[inline(always)]
    pub fn apply(&self, m: &Motion) -> Force {
        Force::new(
            self.a * m.lin + self.b * m.ang,
            self.b.tr_mul(&m.lin) + self.d * m.ang,
        )
    }

    /// `self += o − u uᵀ / d` for a force-like column `u` (ABA: the parent's articulated inertia
    /// gains the child's `I^a = I^A − U Uᵀ / D`); `inv_d = 1 / d`.
    #[inline(always)]
    pub fn add_downdated(&mut self, o: &Sym6, u: &Force, inv_d: f64) {
        let ul = u.lin * inv_d;
        let ua = u.ang * inv_d;
        self.a += o.a - ul * u.lin.transpose();
        self.b += o.b - ul * u.ang.transpose();
        self.d += o.d - ua * u.ang.transpose();
    }

    /// The dense 6×6 matrix `[[a, b], [bᵀ, d]]`.
    #[cfg(test)]
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.b.transpose());
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.d);
        x
    }
}

#[cfg(test)]
mod sym6_tests {
    use super::*;

    fn rnd(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    #[test]
    fn block_inertia_algebra_equals_the_dense_6x6() {
        let mut seed = 7u64;
        for _ in 0..200 {
            let c = Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed));
            let l = Matrix3::from_fn(|_, _| rnd(&mut seed));
            let body = Inertia::new(1.0 + rnd(&mut seed), c, l * l.transpose());
            // A generic symmetric 6×6 (articulated-like): rigid inertia minus a rank-one term.
            let u = Force::new(
                Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed)),
                Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed)),
            );
            let mut s = Sym6::default();
            s.add_downdated(&Sym6::from_inertia(&body), &u, 0.3);
            let x = Se3::from_xyz_rpy(
                [rnd(&mut seed), rnd(&mut seed), rnd(&mut seed)],
                [
                    3.0 * rnd(&mut seed),
                    3.0 * rnd(&mut seed),
                    3.0 * rnd(&mut seed),
                ],
            );
            // Rigid inertia carried to another frame: X* I X*ᵀ.
            let xf = x.force_matrix();
            let dense = xf * body.matrix() * xf.transpose();
            let blocks = Sym6::from_inertia_o(&body.to_origin_form_in(&x)).matrix();
            assert!((dense - blocks).norm() < 1e-13 * dense.norm().max(1.0));
            assert!((Sym6::from_inertia(&body).matrix() - body.matrix()).norm() < 1e-15);
            // Rank-one downdate.
            let uv = u.to_vector();
            let dd = body.matrix() - uv * uv.transpose() * 0.3;
            assert!((s.matrix() - dd).norm() < 1e-14);
            let m = Motion::new(
                Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed)),
                Vector3::new(rnd(&mut seed), rnd(&mut seed), rnd(&mut seed)),
            );
            let h = s.apply(&m).to_vector() - s.matrix() * m.to_vector();
            assert!(h.norm() < 1e-14);
        }
    }
}
