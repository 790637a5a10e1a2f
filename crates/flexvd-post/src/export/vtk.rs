//! The deformed chassis as a VTK XML unstructured grid per frame (ASCII `.vtu`, one
//! poly-line cell per element through its cubic curve points) and a `.pvd` collection
//! that ParaView opens as a time series. Points are the displayed positions
//! `R + A (x + k u)` (k = the chosen magnification, recorded in the file); point data
//! `deformation` is the true deformation `A u` [m] in inertial axes and `magnitude` its norm,
//! so `Warp By Vector` can re-scale it.

use crate::scene::{SEGMENTS, Scene};
use std::fmt::Write;

/// One frame's `.vtu` text. `deformation` = true inertial deformation per point.
pub fn vtu(scene: &Scene, deformation: &[nalgebra::Vector3<f64>]) -> String {
    let n = scene.deformed.len();
    let per = SEGMENTS + 1;
    let cells = n / per;
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray><DataArray type=\"Float64\" Name=\"magnification\" NumberOfTuples=\"1\" format=\"ascii\">{:e}</DataArray></FieldData>",
        scene.t, scene.magnification
    );
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{cells}\">"
    );
    s.push_str("<PointData Vectors=\"deformation\" Scalars=\"magnitude\">\n<DataArray type=\"Float64\" Name=\"deformation\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for d in deformation {
        let _ = writeln!(s, "{:e} {:e} {:e}", d.x, d.y, d.z);
    }
    s.push_str("</DataArray>\n<DataArray type=\"Float64\" Name=\"magnitude\" format=\"ascii\">\n");
    for m in &scene.magnitude {
        let _ = writeln!(s, "{m:e}");
    }
    s.push_str("</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for p in &scene.deformed {
        let _ = writeln!(s, "{:e} {:e} {:e}", p.x, p.y, p.z);
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for c in 0..cells {
        let ids: Vec<String> = (c * per..(c + 1) * per).map(|i| i.to_string()).collect();
        let _ = writeln!(s, "{}", ids.join(" "));
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for c in 0..cells {
        let _ = writeln!(s, "{}", (c + 1) * per);
    }
    // VTK_POLY_LINE = 4.
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..cells {
        s.push_str("4\n");
    }
    s.push_str("</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The `.pvd` collection of `(time, file name)` pairs.
pub fn pvd(frames: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}
