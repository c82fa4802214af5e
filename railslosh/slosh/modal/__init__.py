"""Linear sloshing modes of the actual tank: potential flow on a cut-cell Cartesian grid.

Problem (liquid at rest, tank frame, z down; free surface S the plane z = z_s, liquid z >= z_s)::

    lap(phi) = 0 in V,   d(phi)/dn = 0 on the wetted walls and baffles,
    d(phi)/dn = lambda phi on S  (n outward, i.e. -z: -phi_z = (omega^2/g) phi),
    omega^2 = g lambda.

Weak form ``int_V grad(phi).grad(psi) dV = lambda int_S phi psi dS`` -> ``K phi = lambda M phi``.

Discretisation (finite volumes, FAVOR-style; Hirt & Sicilian 1985): one unknown per open cell
centre and one per free-surface face centre. The grid covers only the liquid, from the rest
level down to the deepest point, so the free surface is a grid plane. A face of open area
fraction ``a`` (from ``TankShape.cell_fractions``: cut walls, closed baffles) carries the flux
``a A (phi_j - phi_i) / h``; walls carry none. Surface unknowns sit on the plane, half a cell
above the top cell centres (second-order surface condition), and ``M`` is their open area.

Eigenpairs. ``K`` is singular (phi = const in every connected liquid volume), ``M`` is
semi-definite. With a shift s > 0, ``T = (K + s M)^-1 M`` is self-adjoint in the M inner
product with eigenvalues 1 / (lambda + s); constants are deflated explicitly. For each
excitation direction e (x, y) a Lanczos process (full reorthogonalisation) is started from the
coordinate e.r of the nodes: the Krylov space then contains only modes that this excitation
drives (Gauss-quadrature property of Lanczos), which avoids computing the dozens of modes that
carry no net force (e.g. transverse modes with longitudinal nodes). ``method="eigsh"`` instead
takes the lowest eigenpairs from ``scipy.sparse.linalg.eigsh`` (shift-invert) and keeps those
with a modal mass: an independent path used to cross-check.

Equivalent mechanical model (derivation in docs/slosh-models.md). With phi_n normalised by
int_S phi_n^2 dS = 1 and X_n = int_S (e.r) phi_n dS, a tank acceleration a e excites the free
surface eta = sum xi_n phi_n with xi_n'' + omega_n^2 xi_n = -lambda_n a X_n, and the liquid's
force on the tank is F.e = -m a - rho sum X_n xi_n''. A point mass m_n on a spring (relative
displacement d_n = rho X_n xi_n / m_n) gives the same force if

    m_n = rho lambda_n X_n^2 = rho (int_V d(phi_n)/de dV)^2 / int_V |grad phi_n|^2 dV

(rectangular tank: m_n / m = 8 tanh(k h) L / (n^3 pi^3 h); Abramson 1966, Ibrahim 2005 ch. 3).
Its position p_n is chosen so that it also carries the mode's angular momentum
rho/lambda_n xi_n' int_V r x grad(phi_n) dV, i.e. ``p_n x e = J_n / (lambda_n X_n)`` with
``J_n = int_V r x grad(phi_n) dV``; the point mass's own weight moment (m_n d_n e x g) is part of
the model. For the rectangular tank this puts m_n at a depth (2/k) tanh(k h / 2) below the
surface, which is Housner's height with base pressure, h[1 - (cosh kh - 2)/(kh sinh kh)], once
his (weightless-mass) convention z_H = z_n - g/omega_n^2 is accounted for. The fixed (rigid)
mass m_0 = m - sum m_n sits where m_0 z_0 + sum m_n z_n = m z_c (static moment exact).

Viscous damping (laminar Stokes layers on the wetted walls; Case & Parkinson 1957, J. Fluid
Mech. 2, 172; Miles 1967, Proc. R. Soc. A 297, 459): the mean dissipation per unit wall area
is rho |u_t|^2 sqrt(nu omega / 8), so that

    zeta_n = 1/2 sqrt(nu / (2 omega_n)) int_wall |grad_t phi_n|^2 dS / int_V |grad phi_n|^2 dV.

``Mode.wall_factor`` holds the ratio of the two integrals (1/m); free-surface and
contact-line dissipation are not included (they add to it for a contaminated surface).
"""

from __future__ import annotations

from .grid import ModalGrid, build_grid, default_cells, is_y_symmetric
from .result import ModalResult, Mode, modes_table
from .solve import compute_modes, eigsh_modes, lanczos_modes

__all__ = [
    "ModalGrid",
    "ModalResult",
    "Mode",
    "build_grid",
    "compute_modes",
    "default_cells",
    "eigsh_modes",
    "is_y_symmetric",
    "lanczos_modes",
    "modes_table",
]
