//! Rigid-body mass properties of the undeformed chassis, summed in closed form per element
//! (a prismatic rod: mass rho A l at its midpoint, inertia rho l Ip about its axis and
//! rho A l^3/12 + rho l I about the section axes) plus the point masses. Independent of the
//! quadrature in `points.rs`, so the two check each other.

use crate::assembly::{element_frame_of, element_length};
use flexvd_files::{MassProperties, Mesh};
use nalgebra::{Matrix3, Vector3};

pub fn mass_properties(mesh: &Mesh) -> MassProperties {
    let rho = mesh.material.density;
    let mut parts: Vec<(f64, Vector3<f64>, Matrix3<f64>)> = Vec::new();
    let mut frame_mass = 0.0;
    for (e, el) in mesh.elements.iter().enumerate() {
        let s = &mesh.sections[el.section];
        let l = element_length(mesh, e);
        let m = rho * s.area * l;
        let mid = (Vector3::from(mesh.nodes[el.nodes[0]].position)
            + Vector3::from(mesh.nodes[el.nodes[1]].position))
            / 2.0;
        let local = Matrix3::from_diagonal(&Vector3::new(
            rho * l * (s.iy + s.iz),
            m * l * l / 12.0 + rho * l * s.iy,
            m * l * l / 12.0 + rho * l * s.iz,
        ));
        let c = element_frame_of(mesh, e);
        parts.push((m, mid, c.transpose() * local * c));
        frame_mass += m;
    }
    let mut equipment_mass = 0.0;
    for p in &mesh.point_masses {
        parts.push((
            p.mass,
            Vector3::from(mesh.nodes[p.node].position),
            Matrix3::from_fn(|r, c| p.inertia[r][c]),
        ));
        equipment_mass += p.mass;
    }
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let com = parts.iter().fold(Vector3::zeros(), |a, p| a + p.1 * p.0) / mass;
    let mut inertia = Matrix3::zeros();
    for (m, x, j) in &parts {
        let r = x - com;
        inertia += j + *m * (r.dot(&r) * Matrix3::identity() - r * r.transpose());
    }
    MassProperties {
        mass,
        center_of_mass: com.into(),
        inertia_cm: std::array::from_fn(|r| std::array::from_fn(|c| inertia[(r, c)])),
        frame_mass,
        equipment_mass,
    }
}
