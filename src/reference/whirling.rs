//! Whirling threshold of a twirling ribbon: linear stability of a straight, twisted rod spun at
//! one end in resistive-force drag (Wolgemuth, Powers & Goldstein, "Twirling and whirling:
//! viscous dynamics of rotating elastic filaments", Phys. Rev. Lett. 84, 1623, 2000; WPG).
//!
//! # The rod and its steady state
//!
//! A rod of length ℓ along e₁ (s from the driven end, s = 0, to the free end, s = ℓ) is spun
//! at ω about e₁ by its driven end. Its cross-section has the width direction d₁ and the normal
//! d₂, bending stiffnesses A₁ about d₁ and A₂ about d₂ (a ribbon: A₁ = E w h³/12 soft,
//! A₂ = E h w³/12), twist stiffness C, and the ribbon drag of [`crate::rod::drag`]: per unit
//! length f = −(ζ∥ t tᵀ + ζ_w d₁d₁ᵀ + ζ_b d₂d₂ᵀ) v + p t, spin torque m = −ζ_r ω_t t, and the
//! twisted-ribbon thrust p = χ τ ω_t (χ = c_χ w²/12, τ the twist rate).
//!
//! Steady twirling: every section spins rigidly at ω, so the axial moment balance N' = ζ_r ω
//! with N(ℓ) = 0 gives N(s) = −ζ_r ω (ℓ − s), the twist rate τ from C τ + c τ³ = N (c the
//! surrogate's trapezoidal stiffening, [`crate::rod::energy`]; τ = N/C without it) and the
//! section angle φ(s) = ∫₀ˢ τ; the thrust gives the axial force T(s) = ∫ₛˡ p = χ ω ∫ₛˡ τ
//! (compression: the fluid pushes the rod towards its driven end; −χ ζ_r ω² (ℓ − s)²/(2C) for
//! c = 0). In the frame co-rotating at
//! ω this state is steady, with d₁(s) = (cos φ, sin φ), d₂ = J d₁ fixed in that frame (J = e₁×).
//!
//! # Linearization (transverse displacement u(s, t), a 2-vector of the co-rotating frame)
//!
//! With F' + f = 0 and M' + t × F + m = 0 (F, M: force and moment of the part beyond s on the
//! part before it), t ≈ e₁ + u', the bending moment 𝔸 J u'' (𝔸 = A₁ d₁d₁ᵀ + A₂ d₂d₂ᵀ) plus the
//! axial torque tilted with the tangent, M⊥ = 𝔸 J u'' + N u', and the transverse part of the
//! spin torque m⊥ = −ζ_r ω u' = −N' u' (WPG keep it: it cancels N' u' in M⊥', which leaves the
//! twist–bend coupling as N u''), the transverse moment balance gives
//! F⊥ = T u' + J[(𝔸 J u'')' + N u'']. The drag of a section moving at u_t in the rotating
//! frame is −𝔻 (u_t + ω J u), 𝔻 = ζ_w d₁d₁ᵀ + ζ_b d₂d₂ᵀ (the ω J u term is the frame's
//! rotation), and the thrust follows the tangent (transverse part p u', with T' = −p), so
//!
//! ```text
//! 𝔻 (u_t + ω J u) = T u'' + J[(𝔸 J u'')'' + (N u'')'],
//! u = u' = 0 at s = 0 (clamped to the spinning head),   u'' = u''' = 0 at s = ℓ (free:
//! M = 0 and F = 0, since N = T = 0 there).
//! ```
//!
//! For an isotropic rod (𝔸 = A, 𝔻 = ζ⊥, χ = 0) the frame term only shifts the frequencies and
//! this is WPG's ζ⊥ u_t = −A u'''' + J(N u'')', whose threshold is ζ_r ω ℓ²/A ≈ 8.9 (tested
//! below). The ribbon adds the anisotropy fixed in the rotating frame and turned by φ(s), the
//! Coriolis-like term ζ ω J u, and the thrust's compression.
//!
//! # The magnetized head
//!
//! The swimmer's head (the magnetized segment) is taken as a rigid body spinning at the field
//! frequency, and the passive tail, of length ℓ = (1 − L0/L) L, is the rod above, with the
//! tail's stiffnesses and drag coefficients taken from the surrogate's discretized body (so
//! they are the same numbers the surrogate uses). The head holds the tail in one of two ways
//! ([`DrivenEnd`]), which bracket a free head: clamped (u = u' = 0), or on a pivot: a head
//! magnetized along d₁ meets no magnetic torque when it turns about d₁, so only the tilt
//! across the width is held (u = 0, u'·d₁ = 0 and zero moment about d₁, −A₁ u''·d₂ = 0).
//! Both leave out the head's own flexibility, its drag and its freedom to translate; the pivot
//! also has a neutral rigid tilt at zero drive, so a round rod on it has no threshold.
//!
//! # Method
//!
//! Chebyshev collocation on N + 1 Gauss–Lobatto points in s/ℓ; the generalized eigenproblem
//! σ 𝔹 u = 𝔸_op u has boundary rows in 𝔹 = 0, which are eliminated: the eight boundary
//! conditions give u at the two points next to each end in terms of the interior values, and
//! the collocated equation at the interior points becomes a standard eigenproblem, solved with
//! nalgebra's real Schur form. The critical spin is where the largest Re σ crosses zero, found
//! by stepping ω up by 5 % from ζ_r ω ℓ²/A₁ = 1/2 and bisecting the first crossing.
use crate::design::Design;
use crate::numerics::quadrature::gauss_legendre;
use crate::rod::drag::DragCoefficients;
use crate::rod::{DragSettings, RodBody, RodSettings};
use nalgebra::{DMatrix, Matrix2};
use std::f64::consts::PI;

/// Eigenvalues above this fraction of the largest magnitude are dropped: they are the
/// unresolved end of the spectrum, where roundoff in the collocated fourth derivative (entries
/// of order n⁸) makes spurious growing modes (seen from n = 96 on).
const UNRESOLVED: f64 = 1e-3;

/// How the driven end holds the rod.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrivenEnd {
    /// Position and tangent fixed: u = u' = 0.
    Clamped,
    /// Position fixed, the tangent held against tilting across the width but free to tilt
    /// towards the normal (a head magnetized along d₁ meets no magnetic torque turning about
    /// d₁): u = 0, u'·d₁ = 0, M·d₁ = 0.
    Pivot,
}

/// A uniform rod spun at one end: stiffnesses, drag coefficients and length [SI].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwirlingRod {
    /// Length ℓ from the driven end to the free end [m].
    pub length: f64,
    /// Bending stiffnesses (A₁ about the width direction, A₂ about the normal) [N·m²].
    pub bending: (f64, f64),
    /// Twist stiffness C [N·m²].
    pub twist: f64,
    /// Trapezoidal twist stiffness c [N·m⁴]: the twist moment is C τ + c τ³.
    pub trapezoidal: f64,
    /// Transverse drag per length (ζ_w along the width, ζ_b along the normal) [Pa·s].
    pub drag: (f64, f64),
    /// Spin drag per length ζ_r [Pa·s·m²].
    pub spin_drag: f64,
    /// Thrust coefficient χ of the twisted ribbon, p = χ τ ω [Pa·s·m²]; 0 for a round rod.
    pub thrust: f64,
    /// The drag's rise towards the body's free end ([`SlenderEnds`]); uniform if `None`.
    pub ends: Option<SlenderEnds>,
}

/// The local slender-body drag of a finite body (the local part of Keller & Rubinow's
/// slender-body theory, J. Fluid Mech. 75, 705, 1976; Götz 2000): a uniform force density f on a
/// straight body of length L and radius r moves it at (f/8πμ)[(I + t tᵀ) ln(4 s(L − s)/r²) +
/// (I − 3 t tᵀ)] at arc length s, so the resistive-force theory's ln(L/r), its value at the
/// middle, becomes ln(2 √(s(L − s))/r) along the body: the drag per length rises towards the
/// ends, where a finite body's drag concentrates. Each coefficient of the surrogate's ribbon
/// rule ([`DragCoefficients::ribbon`], floors included) is scaled at each point by its value
/// with the length 2 √(s(L − s)) over its value with L, and the thrust's (ζ_b − ζ∥) with them.
/// Spin drag has no logarithm and stays uniform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlenderEnds {
    /// The body's length L [m].
    pub body_length: f64,
    /// Arc length of the tail's driven end from the body's other end [m] (the head's length).
    pub start: f64,
    /// The tail's width [m].
    pub width: f64,
    /// The ribbon rule.
    pub drag: DragSettings,
}

impl SlenderEnds {
    /// Factors on ζ∥, ζ_w, ζ_b and the thrust at the tail's point `s` [m] from its driven end.
    fn factors(&self, s: f64) -> [f64; 4] {
        let l = self.body_length;
        let sb = (self.start + s).clamp(0.0, l);
        // The ratios depend on neither the viscosity nor the thickness.
        let rule = |length: f64| DragCoefficients::ribbon(&self.drag, length, self.width, 0.0, 1.0);
        let (local, uniform) = (rule(2.0 * (sb * (l - sb)).sqrt()), rule(l));
        [
            local.parallel / uniform.parallel,
            local.edgewise / uniform.edgewise,
            local.broadside / uniform.broadside,
            local.chiral / uniform.chiral,
        ]
    }
}

/// Chebyshev–Gauss–Lobatto points on [0, 1] (ascending) and the differentiation matrix
/// (Trefethen, "Spectral Methods in MATLAB", 2000, cheb.m, mapped by x = (1 − y)/2).
fn chebyshev(n: usize) -> (Vec<f64>, DMatrix<f64>) {
    let y: Vec<f64> = (0..=n).map(|j| (PI * j as f64 / n as f64).cos()).collect();
    let c = |j: usize| if j == 0 || j == n { 2.0 } else { 1.0 };
    let mut d = DMatrix::zeros(n + 1, n + 1);
    for i in 0..=n {
        for j in 0..=n {
            if i != j {
                let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
                d[(i, j)] = c(i) / c(j) * sign / (y[i] - y[j]);
            }
        }
        d[(i, i)] = -(0..=n).filter(|&j| j != i).map(|j| d[(i, j)]).sum::<f64>();
    }
    (y.iter().map(|y| 0.5 * (1.0 - y)).collect(), d * -2.0)
}

/// The scalar operator `m` acting on each of the two components (m ⊗ I₂).
fn on_both(m: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(2 * m.nrows(), 2 * m.ncols(), |i, j| {
        if i % 2 == j % 2 {
            m[(i / 2, j / 2)]
        } else {
            0.0
        }
    })
}

/// Block-diagonal matrix of one 2×2 block per point.
fn pointwise(blocks: &[Matrix2<f64>]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(2 * blocks.len(), 2 * blocks.len());
    for (k, b) in blocks.iter().enumerate() {
        m.view_mut((2 * k, 2 * k), (2, 2)).copy_from(b);
    }
    m
}

impl TwirlingRod {
    /// The passive part of a design's surrogate body as a rod clamped to the head: the total
    /// length of the unmagnetized segments, with the stiffnesses and drag of the first of them
    /// (a uniform ribbon). `None` if the body has no passive segment.
    pub fn passive_part(body: &RodBody) -> Option<Self> {
        let passive: Vec<_> = body
            .segs
            .iter()
            .filter(|s| s.moment.norm() == 0.0)
            .collect();
        let s = passive.first()?;
        Some(TwirlingRod {
            length: passive.iter().map(|s| s.l0).sum(),
            bending: (s.bend.y, s.bend.z),
            twist: s.bend.x,
            trapezoidal: s.trapezoidal,
            drag: (s.drag.edgewise, s.drag.broadside),
            spin_drag: s.drag.twist,
            // The coupling of crate::rod::drag::segment_drag: χ = c_χ w²/12.
            thrust: s.drag.chiral * s.width * s.width / 12.0,
            ends: None,
        })
    }

    /// The same tail with the local slender-body drag of the whole body ([`SlenderEnds`]), the
    /// tail running from the head to the body's free end.
    pub fn with_slender_ends(self, body: &RodBody, drag: &DragSettings) -> Self {
        let width = body
            .segs
            .iter()
            .find(|s| s.moment.norm() == 0.0)
            .map_or(0.0, |s| s.width);
        TwirlingRod {
            ends: Some(SlenderEnds {
                body_length: body.length,
                start: body.length - self.length,
                width,
                drag: *drag,
            }),
            ..self
        }
    }

    /// Factors on ζ∥, ζ_w, ζ_b and the thrust at `x` = s/ℓ along the tail (1 without
    /// [`SlenderEnds`]).
    fn factors(&self, x: f64) -> [f64; 4] {
        self.ends.map_or([1.0; 4], |e| e.factors(x * self.length))
    }

    /// Time unit ζ_b ℓ⁴ / A₁ [s] of the dimensionless eigenproblem.
    fn time_unit(&self) -> f64 {
        self.drag.1 * self.length.powi(4) / self.bending.0
    }

    /// Eigenvalues σ [1/s] (u ∝ e^{σt} in the co-rotating frame) at spin `omega` [rad/s],
    /// with `n` Chebyshev intervals (n ≥ 8).
    pub fn eigenvalues(&self, end: DrivenEnd, omega: f64, n: usize) -> Vec<nalgebra::Complex<f64>> {
        assert!(n >= 8, "at least 8 Chebyshev intervals");
        let (a1, a2) = self.bending;
        let (zw, zb) = self.drag;
        let l = self.length;
        // Dimensionless drive: N ℓ/A₁ = −Γ (1 − x), T ℓ²/A₁, section angle φ, frame rotation.
        let gamma = self.spin_drag * omega * l * l / a1;
        let frame = omega * self.time_unit();
        let (x, d1) = chebyshev(n);
        // Base twist: φ(x) = ℓ ∫₀ˣ τ and T ℓ²/A₁ = (χ ω ℓ³/A₁) ∫ₓ¹ τ, τ in units of 1/ℓ (a
        // smooth integrand: 16 Gauss–Legendre points integrate it to roundoff).
        let rule = gauss_legendre(16);
        let tau = |x: f64| self.twist_rate(-self.spin_drag * omega * l * (1.0 - x)) * l;
        let integral = |(a, b): (f64, f64), f: &dyn Fn(f64) -> f64| {
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            rule.iter()
                .map(|&(t, w)| w * f(mid + half * t))
                .sum::<f64>()
                * half
        };
        let (k1, k2) = (on_both(&d1), on_both(&(&d1 * &d1)));
        let k3 = on_both(&(&d1 * &d1 * &d1));
        let j = Matrix2::new(0.0, -1.0, 1.0, 0.0);
        let frames: Vec<Matrix2<f64>> = x
            .iter()
            .map(|&x| {
                let phi = integral((0.0, x), &tau);
                Matrix2::new(phi.cos(), -phi.sin(), phi.sin(), phi.cos())
            })
            .collect();
        let along = |w: &dyn Fn(f64) -> (f64, f64)| -> Vec<Matrix2<f64>> {
            frames
                .iter()
                .zip(&x)
                .map(|(r, &x)| {
                    let (w1, w2) = w(x);
                    r * Matrix2::new(w1, 0.0, 0.0, w2) * r.transpose()
                })
                .collect()
        };
        let scalar = |f: &dyn Fn(f64) -> f64| -> Vec<Matrix2<f64>> {
            x.iter().map(|&x| Matrix2::identity() * f(x)).collect()
        };
        let jb = pointwise(&vec![j; n + 1]);
        let stiffness = pointwise(&along(&|_| (1.0, a2 / a1)));
        let mobility: Vec<_> = along(&|x| {
            let [_, gw, gb, _] = self.factors(x);
            (zw / zb * gw, gb)
        })
        .iter()
        .map(|d| d.try_inverse().expect("positive drag"))
        .collect();
        let axial = pointwise(&scalar(&|x| -gamma * (1.0 - x)));
        let tension = pointwise(&scalar(&|x| {
            // ∫ₓ¹ (χ(s)/χ) τ: the thrust's compression, with χ's factor along the tail.
            let thrust = |x: f64| tau(x) * self.factors(x)[3];
            self.thrust * omega * l * l / a1 * integral((x, 1.0), &thrust)
        }));
        // 𝔻⁻¹ {T u'' + J[(𝔸 J u'')'' + (N u'')']} − Ω J u.
        let force = &tension * &k2 + &jb * (&k2 * &stiffness * &jb * &k2 + &k1 * &axial * &k2);
        let op = pointwise(&mobility) * force - &jb * frame;
        // Boundary conditions at the driven end (u, u') and the free end (u'', u''').
        let m = 2 * (n + 1);
        let mut bc = DMatrix::zeros(8, m);
        // Component 0 is along d₁ (the width) at s = 0, component 1 along d₂ (the normal).
        for c in 0..2 {
            bc[(c, c)] = 1.0;
            let tilt = match (end, c) {
                (DrivenEnd::Pivot, 1) => &k2,
                _ => &k1,
            };
            bc.row_mut(2 + c).copy_from(&tilt.row(c));
            bc.row_mut(4 + c).copy_from(&k2.row(m - 2 + c));
            bc.row_mut(6 + c).copy_from(&k3.row(m - 2 + c));
        }
        let edge: Vec<usize> = (0..4).chain(m - 4..m).collect();
        let inner: Vec<usize> = (4..m - 4).collect();
        let pick = |a: &DMatrix<f64>, r: &[usize], c: &[usize]| {
            DMatrix::from_fn(r.len(), c.len(), |i, k| a[(r[i], c[k])])
        };
        let all: Vec<usize> = (0..8).collect();
        let elimination = -pick(&bc, &all, &edge)
            .lu()
            .solve(&pick(&bc, &all, &inner))
            .expect("boundary conditions determine the edge values");
        let reduced = pick(&op, &inner, &inner) + pick(&op, &inner, &edge) * elimination;
        let unit = self.time_unit();
        let all = reduced.complex_eigenvalues();
        let largest = all.iter().map(|s| s.norm()).fold(0.0, f64::max);
        all.iter()
            .filter(|s| s.norm() < UNRESOLVED * largest)
            .map(|s| s / unit)
            .collect()
    }

    /// Twist rate τ [1/m] under the twist moment `moment` [N·m]: the root of C τ + c τ³ = N
    /// (unique, as the left side increases), by Newton from N/C, which it approaches from above
    /// in magnitude.
    fn twist_rate(&self, moment: f64) -> f64 {
        let (c, k) = (self.twist, self.trapezoidal);
        let mut tau = moment / c;
        for _ in 0..100 {
            let step = (c * tau + k * tau.powi(3) - moment) / (c + 3.0 * k * tau * tau);
            tau -= step;
            if step.abs() <= 1e-14 * tau.abs() {
                break;
            }
        }
        tau
    }

    /// Largest growth rate max Re σ [1/s] at spin `omega` with `n` Chebyshev intervals.
    pub fn growth_rate(&self, end: DrivenEnd, omega: f64, n: usize) -> f64 {
        self.eigenvalues(end, omega, n)
            .iter()
            .map(|s| s.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Spin rate [rad/s] at which the twirling rod first whirls (the largest Re σ crosses
    /// zero), with `n` Chebyshev intervals; `None` if it is still stable at
    /// ζ_r ω ℓ²/A₁ = 10⁴.
    pub fn critical_spin(&self, end: DrivenEnd, n: usize) -> Option<f64> {
        let unit = self.bending.0 / (self.spin_drag * self.length * self.length);
        let mut lo = 0.5 * unit;
        if self.growth_rate(end, lo, n) > 0.0 {
            return None;
        }
        let mut hi = lo;
        while self.growth_rate(end, hi, n) <= 0.0 {
            lo = hi;
            hi *= 1.05;
            if hi > 1e4 * unit {
                return None;
            }
        }
        while hi - lo > 1e-9 * hi {
            let mid = 0.5 * (lo + hi);
            if self.growth_rate(end, mid, n) > 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// [`TwirlingRod::critical_spin`] as the fluid number of `design` driven at that spin
    /// (Fn ∝ μ f, so the spin is reached by raising the viscosity or the frequency).
    pub fn critical_fn(&self, design: &Design, end: DrivenEnd, n: usize) -> Option<f64> {
        let omega = self.critical_spin(end, n)?;
        Some(design.nondim().fn_ * omega / (2.0 * PI * design.frequency()))
    }
}

/// The whirling threshold of a design with a magnetized head and a passive tail, as the fluid
/// number Fn at which the tail clamped to the head spinning at the field frequency first
/// whirls (at the design's geometry and material; Fn ∝ μ f, so it is reached by raising the
/// viscosity or the frequency). `None` without a passive part or a threshold.
pub fn whirling_fn(
    design: &Design,
    settings: &RodSettings,
    end: DrivenEnd,
    n: usize,
) -> Option<f64> {
    TwirlingRod::passive_part(&RodBody::new(design, settings))?.critical_fn(design, end, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::design_file::load_design;
    use crate::rod::RodModel;
    use std::path::Path;

    /// A round rod in units A = ζ⊥ = ζ_r = ℓ = 1, so that ω is ζ_r ω ℓ²/A.
    fn round() -> TwirlingRod {
        TwirlingRod {
            length: 1.0,
            bending: (1.0, 1.0),
            twist: 1.0,
            trapezoidal: 0.0,
            drag: (1.0, 1.0),
            spin_drag: 1.0,
            thrust: 0.0,
            ends: None,
        }
    }

    /// The passive tail of designs/drag-induced.toml on the default surrogate.
    fn drag_induced_tail() -> TwirlingRod {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let design = load_design(&root.join("designs/drag-induced.toml"), &[]).unwrap();
        let model = RodModel::load(Some(&root.join("designs/x.toml")), &[]).unwrap();
        TwirlingRod::passive_part(&RodBody::new(&design, &model.settings)).unwrap()
    }

    /// A round rod clamped at its spinning end whirls at ζ_r ω ℓ²/A = 8.9: Wolgemuth, Powers &
    /// Goldstein 2000 (PRL 84, 1623), as quoted (ω_c = 8.9 E_b/(ξ_r L²), clamped end driven at
    /// a given rate, free far end) by the whirling test of Maxian, Mogilner & Donev's slender-
    /// body code ("The hydrodynamics of a twisting, bending, inextensible filament in Stokes
    /// flow", Sec. 5.3). Two significant figures, so within 1 % (seen 8.865).
    #[test]
    fn round_rod_whirls_at_the_wpg_threshold() {
        let gamma = round().critical_spin(DrivenEnd::Clamped, 48).unwrap();
        assert!((gamma / 8.9 - 1.0).abs() < 0.01, "{gamma}");
    }

    /// Without drive the modes relax as a cantilever's: the slowest, twice (one per direction),
    /// at −β₁⁴ A/(ζ ℓ⁴) with β₁ = 1.8751041 (cos β cosh β = −1), within 1e-6; none grows.
    #[test]
    fn undriven_rod_relaxes_as_a_cantilever() {
        let mut rates: Vec<f64> = round()
            .eigenvalues(DrivenEnd::Clamped, 0.0, 48)
            .iter()
            .map(|s| s.re)
            .collect();
        rates.sort_by(|a, b| b.total_cmp(a));
        let beam = -1.875_104_068_7_f64.powi(4);
        for r in &rates[..2] {
            assert!((r / beam - 1.0).abs() < 1e-6, "{r} vs {beam}");
        }
        assert!(rates[2] < 30.0 * beam, "next mode {}", rates[2]);
    }

    /// The base twist solves C τ + c τ³ = N (to 1e-12 relative, over moments from 1e-3 to 10³
    /// times C/ℓ, where the cubic term is negligible and where it carries nearly all of N), and is
    /// N/C without the trapezoidal term.
    #[test]
    fn base_twist_solves_the_trapezoidal_balance() {
        let tail = drag_induced_tail();
        assert!(tail.trapezoidal > 0.0);
        let unit = tail.twist / tail.length;
        for k in -3..=3 {
            for sign in [-1.0, 1.0] {
                let n = sign * unit * 10f64.powi(k);
                let tau = tail.twist_rate(n);
                let balance = tail.twist * tau + tail.trapezoidal * tau.powi(3);
                assert!((balance / n - 1.0).abs() < 1e-12, "N = {n:e}: {balance:e}");
                let linear = TwirlingRod {
                    trapezoidal: 0.0,
                    ..tail
                };
                assert_eq!(linear.twist_rate(n), n / tail.twist);
            }
        }
    }

    /// The threshold of the twisted ribbon changes by less than 0.5 % from 48 to 96 intervals
    /// (seen 5e-7), and 48 is resolved: 32 intervals are not (their threshold is 30 % low).
    #[test]
    fn ribbon_threshold_converges() {
        let rod = drag_induced_tail();
        let (a, b) = (
            rod.critical_spin(DrivenEnd::Clamped, 48).unwrap(),
            rod.critical_spin(DrivenEnd::Clamped, 96).unwrap(),
        );
        assert!((a / b - 1.0).abs() < 0.005, "{a} {b}");
    }

    /// The slender-body factors are 1 at the body's middle, where ln(2 √(s(L − s))/r) is
    /// RFT's ln(L/r) (to 1e-12), and rise monotonically towards the free end.
    #[test]
    fn slender_ends_match_rft_at_the_middle_and_rise_at_the_tip() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let design = load_design(&root.join("designs/drag-induced.toml"), &[]).unwrap();
        let model = RodModel::load(Some(&root.join("designs/x.toml")), &[]).unwrap();
        let body = RodBody::new(&design, &model.settings);
        let tail = TwirlingRod::passive_part(&body).unwrap();
        let ends = tail
            .with_slender_ends(&body, &model.settings.drag)
            .ends
            .unwrap();
        let middle = 0.5 * ends.body_length - ends.start;
        for f in &ends.factors(middle)[..3] {
            assert!((f - 1.0).abs() < 1e-12, "{f}");
        }
        let mut last = [1.0; 3];
        for k in 1..=20 {
            let f = ends.factors(middle + (tail.length - middle) * k as f64 / 20.0);
            assert!((0..3).all(|c| f[c] >= last[c]), "{f:?} after {last:?}");
            last = [f[0], f[1], f[2]];
        }
        assert!(last[2] > 2.0, "{last:?}");
    }

    /// With equal stiffnesses and drags the ribbon is a round rod: its twist (here 6 rad over
    /// the tail at threshold) and the frame's rotation change no growth rate, so it whirls at
    /// the round rod's ζ_r ω ℓ²/A (within 1e-6).
    #[test]
    fn isotropic_limit_is_the_round_rod() {
        let tail = drag_induced_tail();
        let rod = TwirlingRod {
            bending: (tail.bending.0, tail.bending.0),
            drag: (tail.drag.1, tail.drag.1),
            thrust: 0.0,
            ..tail
        };
        let unit = rod.bending.0 / (rod.spin_drag * rod.length * rod.length);
        let gamma = rod.critical_spin(DrivenEnd::Clamped, 48).unwrap() / unit;
        let round = round().critical_spin(DrivenEnd::Clamped, 48).unwrap();
        assert!((gamma / round - 1.0).abs() < 1e-6, "{gamma} {round}");
    }
}
