//! Exports for other tools: the time histories as CSV ([`csv`]) and the deformed chassis
//! as a VTK time series ([`vtk`], `.vtu` per frame plus a `.pvd` collection for ParaView).

pub mod csv;
pub mod vtk;
