//! Stress modes (issue 11): the section forces of every element per unit modal coordinate,
//! precomputed here so that recovery in vpost is a product with the logged modal
//! coordinates. For element e and a nodal displacement field u: local end forces
//! `f = K_local T u_e` (beam.rs, the element stiffness of eqn 49's element), then the
//! section forces at both ends (flexvd-stress's `SectionForces`, sign convention there).

use crate::assembly::{element_frame_of, element_length};
use crate::beam::{stiffness_local, transformation};
use crate::chassis::section_props_of;
use faer::Mat;
use flexvd_files::{Mesh, StressModes};
use flexvd_stress::SectionForces;
use nalgebra::SVector;

/// Section forces at both ends of element `e` for the nodal field `u` (6 DOF per node,
/// body axes; `u(i)` returns entry i).
pub fn element_section_forces(
    mesh: &Mesh,
    e: usize,
    u: impl Fn(usize) -> f64,
) -> [SectionForces; 2] {
    let el = &mesh.elements[e];
    let sec = section_props_of(&mesh.sections[el.section]);
    let l = element_length(mesh, e);
    let mat = &mesh.material;
    let t = transformation(&element_frame_of(mesh, e));
    let k = stiffness_local(mat.youngs_modulus, mat.shear_modulus(), &sec, l);
    let ue = SVector::<f64, 12>::from_fn(|i, _| u(6 * el.nodes[i / 6] + i % 6));
    let f = k * (t * ue);
    SectionForces::ends_from_end_forces(&std::array::from_fn(|i| f[i]))
}

/// The stress modes of the modal matrix `b` (n x modes).
pub fn stress_modes(mesh: &Mesh, b: &Mat<f64>) -> StressModes {
    let ne = mesh.elements.len();
    let nm = b.ncols();
    let mut data = Vec::with_capacity(12 * ne * nm);
    for a in 0..nm {
        for e in 0..ne {
            let [s1, s2] = element_section_forces(mesh, e, |i| b[(i, a)]);
            data.extend_from_slice(&s1.to_array());
            data.extend_from_slice(&s2.to_array());
        }
    }
    StressModes {
        elements: ne,
        modes: nm,
        data,
    }
}

/// Largest von Mises stress of every element for the nodal field `u` (both ends, every
/// fibre point of flexvd-stress's section model) [Pa]: the direct (non-modal) recovery,
/// used for full static solutions (the at-rest check, the chassis calibration).
pub fn element_max_von_mises(
    mesh: &Mesh,
    u: impl Fn(usize) -> f64 + Copy,
) -> Result<Vec<f64>, flexvd_stress::StressError> {
    let mut pts = Vec::new();
    (0..mesh.elements.len())
        .map(|e| {
            pts.clear();
            let sec = &mesh.sections[mesh.elements[e].section];
            for sf in element_section_forces(mesh, e, u) {
                flexvd_stress::fibre_stresses(sec, &sf, &mut pts)?;
            }
            Ok(pts.iter().map(|p| p.von_mises).fold(0.0, f64::max))
        })
        .collect()
}
