//! `--export DIR`: the model and its modes in plain formats, enough for another FE code to
//! rebuild the same model and compare (docs/export-format.md): CSV tables, JSON for the
//! material and node sets, Matrix Market for K and M (also the input of the SciPy anchor
//! in scripts/). Every file is written atomically.

use anyhow::Result;
use flexvd_fem::Prepared;
use flexvd_fem::assembly::Triplets;
use flexvd_files::{SectionShape, write_atomic};
use std::fmt::Write as _;
use std::path::Path;

fn matrix_market(t: &Triplets) -> String {
    // Sum duplicates, keep the lower triangle (symmetric format).
    let mut map = std::collections::BTreeMap::new();
    for &(i, j, v) in &t.entries {
        if i >= j {
            *map.entry((j, i)).or_insert(0.0) += v;
        }
    }
    let mut s = String::with_capacity(map.len() * 40);
    let _ = writeln!(s, "%%MatrixMarket matrix coordinate real symmetric");
    let _ = writeln!(
        s,
        "% flexvd fe-prep export; DOF 6*node_index + (ux,uy,uz,rx,ry,rz), 1-based here"
    );
    let _ = writeln!(s, "{} {} {}", t.n, t.n, map.len());
    for ((c, r), v) in map {
        let _ = writeln!(s, "{} {} {:e}", r + 1, c + 1, v);
    }
    s
}

pub fn export(dir: &Path, prep: &Prepared) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let f = &prep.file;
    let mesh = &f.mesh;
    let w = |name: &str, text: String| write_atomic(&dir.join(name), text.as_bytes());

    let mut s = String::from("index,id,x,y,z\n");
    for (i, n) in mesh.nodes.iter().enumerate() {
        let _ = writeln!(
            s,
            "{i},{},{:e},{:e},{:e}",
            n.id, n.position[0], n.position[1], n.position[2]
        );
    }
    w("nodes.csv", s)?;

    let mut s = String::from("id,node1_id,node2_id,section,local_y_x,local_y_y,local_y_z\n");
    for e in &mesh.elements {
        let y = e.frame[1];
        let _ = writeln!(
            s,
            "{},{},{},{},{:e},{:e},{:e}",
            e.id,
            mesh.nodes[e.nodes[0]].id,
            mesh.nodes[e.nodes[1]].id,
            mesh.sections[e.section].name,
            y[0],
            y[1],
            y[2]
        );
    }
    w("elements.csv", s)?;

    let mut s = String::from("name,shape,area,iy,iz,torsion,dimensions\n");
    for sec in &mesh.sections {
        let (shape, dims) = match &sec.shape {
            SectionShape::Tube {
                outer_diameter,
                wall,
            } => (
                "tube",
                format!("outer_diameter={outer_diameter};wall={wall}"),
            ),
            SectionShape::Box {
                height,
                width,
                wall,
            } => ("box", format!("height={height};width={width};wall={wall}")),
            SectionShape::General => ("general", String::new()),
        };
        let _ = writeln!(
            s,
            "{},{shape},{:e},{:e},{:e},{:e},{dims}",
            sec.name, sec.area, sec.iy, sec.iz, sec.torsion
        );
    }
    w("sections.csv", s)?;

    let mut s = String::from("name,node_id,mass,ixx,iyy,izz\n");
    for p in &mesh.point_masses {
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{:e},{:e}",
            p.name,
            mesh.nodes[p.node].id,
            p.mass,
            p.inertia[0][0],
            p.inertia[1][1],
            p.inertia[2][2]
        );
    }
    w("point_masses.csv", s)?;

    let sets: serde_json::Map<String, serde_json::Value> = mesh
        .node_sets
        .iter()
        .map(|ns| {
            (
                ns.name.clone(),
                serde_json::json!(
                    ns.nodes
                        .iter()
                        .map(|&i| mesh.nodes[i].id)
                        .collect::<Vec<_>>()
                ),
            )
        })
        .collect();
    let model = serde_json::json!({
        "name": f.input_name,
        "input_hash": f.input_hash,
        "units": f.units,
        "material": mesh.material,
        "shear_modulus": mesh.material.shear_modulus(),
        "element": "12-DOF Euler-Bernoulli beam, consistent mass with rotary and torsional inertia (paper eqn 49)",
        "node_sets": sets,
        "body_origin": f.body_origin,
        "frequencies_hz": f.frequencies_hz,
    });
    w("model.json", serde_json::to_string_pretty(&model)?)?;

    let nm = f.frequencies_hz.len();
    let mut s = String::from("node_id,dof");
    for a in 0..nm {
        let _ = write!(s, ",mode{}", a + 1);
    }
    s.push('\n');
    const DOF: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];
    for (i, n) in mesh.nodes.iter().enumerate() {
        for (k, d) in DOF.iter().enumerate() {
            let _ = write!(s, "{},{d}", n.id);
            for a in 0..nm {
                let _ = write!(s, ",{:e}", f.modal_matrix.get(6 * i + k, a));
            }
            s.push('\n');
        }
    }
    w("modes.csv", s)?;
    w("K.mtx", matrix_market(&prep.k))?;
    w("M.mtx", matrix_market(&prep.m))?;
    Ok(())
}
