"""Real robot meshes (tests/meshes/real/README.md: sources, commits, licences): what rigc makes of
each, word for word: loaded as is, loaded with the hygiene's warning, refused with every defect
and the weld that closes it, repaired on request."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rigc.meshes.errors import MeshFileError
from rigc.meshes.formats import read_mesh
from rigc.meshes.solid import solid_mesh

REAL = Path(__file__).resolve().parent / "meshes" / "real"
Z_UP = "the file says Z_UP; coordinates are read as stored (no axis conversion)"

# file: (triangles, volume (m^3, as the file's units), the hygiene's warnings, the reader's notes)
LOADS = {
    "franka_fer_collision_link0.stl": (200, 0.00299646943748871, (), ()),
    "franka_fer_visual_finger.dae": (624, 1.122098834251984e-05, (), (Z_UP,)),
    "unitree_go1_depthCamera.dae": (1232, 1.2680094098981874e-05, (), (Z_UP,)),
    "unitree_g1_left_hand_thumb_0_link.STL": (
        176,
        1.1218927143635282e-05,
        ("merged 4 vertices closer than 4.04e-11 (float noise: 1e-9 of the mesh's size) to another",),
        (),
    ),
}


def refusal(raw, **kw) -> str:
    """The message a mesh is refused with (it must be refused)."""
    with pytest.raises(MeshFileError) as info:
        solid_mesh(raw, **kw)
    return str(info.value)


@pytest.mark.parametrize("name", sorted(LOADS))
def test_a_real_mesh_loads_with_exactly_these_warnings(name):
    triangles, volume, changes, notes = LOADS[name]
    solid = solid_mesh(read_mesh(REAL / name))
    assert len(solid.faces) == triangles
    assert solid.volume == pytest.approx(volume, rel=1e-9)
    assert solid.changes == changes and solid.notes == notes and not solid.flipped


def test_a_cad_mesh_with_cracks_gets_the_weld_that_closes_it():
    """Unitree G1's ankle link: two cracks 1e-8 wide (10 boundary edges). The hint is a weld the
    check has run with; with it the link loads, keeping every face."""
    raw = read_mesh(REAL / "unitree_g1_left_ankle_pitch_link.STL")
    assert refusal(raw) == (
        "the mesh is not closed: it has 10 boundary edges (holes or cracks in the surface), e.g. the edge "
        "from (-0.00475529, 0.00555782, 0.00154508) to (-0.00499999, 0.00555782, -7.0373e-09); try "
        "`weld: 2e-08`, which closes it (it merges 3 vertices)"
    )
    welded = solid_mesh(raw, 2e-08)
    assert len(welded.faces) == len(raw.faces) == 1422
    assert welded.changes == ("weld 2e-08 merged 3 vertices into others",)


def test_repair_holes_fills_a_real_cad_mesh_and_keeps_its_shape():
    """`repair: holes` closes the ankle link with 6 new faces, every original face kept, the
    volume that of the welded link within 0.1% (the patches are the cracks' area, near zero)."""
    raw = read_mesh(REAL / "unitree_g1_left_ankle_pitch_link.STL")
    repaired = solid_mesh(raw, repair="holes")
    assert repaired.repaired == "holes: filled 2 holes (10 boundary edges) with 6 new faces"
    assert len(repaired.faces) == 1428
    assert repaired.volume == pytest.approx(solid_mesh(raw, 2e-08).volume, rel=1e-3)
    lo, hi = raw.vertices.min(0), raw.vertices.max(0)
    assert np.allclose(repaired.vertices.min(0), lo) and np.allclose(repaired.vertices.max(0), hi)


def test_a_mesh_with_an_edge_of_four_faces_is_refused_and_either_repair_takes_it():
    """Unitree G1's gripper collision mesh: two bodies touching along one edge (four faces there).
    Refused as it is; `repair: holes` cuts it apart along that edge (MeshFix's loader), which
    leaves two closed bodies and every face; `repair: hull` takes its convex hull."""
    raw = read_mesh(REAL / "unitree_g1_dex1_col_1.stl")
    assert refusal(raw) == (
        "the mesh is not manifold: 1 edge is shared by more than two faces, e.g. the edge from "
        "(0.0912778, -0.0263904, 0.0104) to (0.0912778, -0.0263904, -0.0104)"
    )
    cut = solid_mesh(raw, repair="holes")
    assert cut.repaired == "holes: cut the mesh apart along 1 edge of more than two faces"
    assert len(cut.faces) == len(raw.faces) == 1516
    assert cut.volume == pytest.approx(1.1525272614863633e-05, rel=1e-9)
    hull = solid_mesh(raw, repair="hull")
    assert hull.repaired == "hull: its convex hull, 222 faces instead of 1,516"
    assert hull.volume == pytest.approx(1.7407584097116548e-05, rel=1e-9)


def test_repair_holes_winds_a_closed_mesh_whose_export_flipped_some_faces():
    """The Pioneer 3-AT's top plate (tests/robots/p3at): closed, no hole, but 22 edges run the
    same way on both sides. `repair: holes` passes it through MeshFix's loader, which winds each
    shell consistently: every triangle kept (as point sets), where only a hull took it before."""
    path = REAL.parent.parent / "robots" / "p3at" / "meshes" / "p3at_meshes" / "top.stl"
    raw = read_mesh(path)
    assert refusal(raw).startswith("the mesh is not consistently wound: 22 edges join faces")
    whole = solid_mesh(raw, repair="holes")
    assert (
        whole.repaired
        == "holes: found no hole; wound its faces consistently (22 edges ran the same way on both sides)"
    )
    triangles = {frozenset(map(tuple, np.round(t, 12))) for t in raw.vertices[raw.faces]}
    assert {frozenset(map(tuple, np.round(t, 12))) for t in whole.vertices[whole.faces]} == triangles
    assert len(whole.faces) == 248 and whole.volume > 0
    assert solid_mesh(raw, repair="hull").volume > whole.volume  # the hull it had been given


def test_collada_content_after_the_document_is_ignored_with_a_note(tmp_path):
    """ros-industrial's KUKA LBR iiwa 14 base_link.dae goes on for 78 kB after its closing
    </COLLADA> (lxml refuses such a file outright): rigc reads the document up to its end, says
    so, and gets exactly the mesh of the file without the rest. A comment there is allowed XML
    and needs no note; a document cut short is still refused."""
    source = (REAL.parent / "cube_mm_nodes.dae").read_bytes()
    clean = read_mesh(REAL.parent / "cube_mm_nodes.dae")
    tailed = tmp_path / "tailed.dae"
    tail = b"   \n        </polylist>\n      </mesh>\n    </geometry>\n"
    tailed.write_bytes(source + tail)
    after = len(source + tail) - source.index(b"</COLLADA>") - len(b"</COLLADA>")
    raw = read_mesh(tailed)
    assert raw.notes[0] == (
        f"the file goes on for {after} bytes after its closing </COLLADA>; rigc read the document up to it and ignored the rest"
    )
    assert raw.notes[1:] == clean.notes
    assert np.array_equal(raw.vertices, clean.vertices) and np.array_equal(raw.faces, clean.faces)
    commented = tmp_path / "commented.dae"
    commented.write_bytes(source + b"\n<!-- exported by hand -->\n")
    assert read_mesh(commented).notes == clean.notes
    cut = tmp_path / "cut.dae"
    cut.write_bytes(source[: source.index(b"</COLLADA>")])
    with pytest.raises(MeshFileError, match="the file is not a valid Collada file"):
        read_mesh(cut)


def test_collada_applies_the_unit_and_the_node_transforms():
    """tests/meshes/cube_mm_nodes.dae: one 2000 mm cube instanced at +3000 mm and, mirrored in X,
    at -3000 mm; read in metres, both instances outward (no inversion), two bodies."""
    raw = read_mesh(REAL.parent / "cube_mm_nodes.dae")
    assert raw.notes == (
        "coordinates scaled by the file's unit (0.001 m) into metres",
        Z_UP,
    )
    assert raw.bodies is not None and set(raw.bodies.tolist()) == {0, 1}
    solid = solid_mesh(raw)
    assert np.allclose(solid.vertices.min(0), [-4, -1, -1]) and np.allclose(solid.vertices.max(0), [4, 1, 1])
    assert solid.volume == pytest.approx(16.0) and not solid.flipped


CUBE_FACES = np.array(
    [
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ]
)
CUBE_FACES = np.ascontiguousarray(CUBE_FACES[:, ::-1])  # wound outward
CUBE_POINTS = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])


def test_small_loops_are_closed_wound_against_the_boundary_and_long_ones_left():
    from rigc.meshes.hygiene import edges_pair_up
    from rigc.meshes.measure import signed_volume
    from rigc.meshes.repair import SMALL_LOOP_EDGES, close_small_loops

    assert signed_volume(CUBE_POINTS, CUBE_FACES) == pytest.approx(1.0)
    for removed in ([3], [2, 3]):  # a 3-edge loop, then a 4-edge one (two faces of one side)
        open_cube = np.delete(CUBE_FACES, removed, axis=0)
        closed, left = close_small_loops(open_cube)
        assert left == 0 and len(closed) == 12 and edges_pair_up(closed, 8)
        assert signed_volume(CUBE_POINTS, closed) == pytest.approx(1.0)
    # a prism of 2 * (SMALL_LOOP_EDGES + 1) sides without its caps: two long loops stay open
    n = SMALL_LOOP_EDGES + 1
    ring = np.arange(n)
    tube = np.concatenate(
        [
            np.stack([ring, (ring + 1) % n, ring + n], 1),
            np.stack([(ring + 1) % n, (ring + 1) % n + n, ring + n], 1),
        ]
    )
    same, left = close_small_loops(tube)
    assert left == 2 and np.array_equal(same, tube)


def test_scraps_that_enclose_nothing_are_dropped_only_beside_a_solid():
    from rigc.meshes.repair import drop_flat_shells

    scrap_points = np.array([[3.0, 0, 0], [4.0, 0, 0], [3.0, 1.0, 0]])
    points = np.vstack([CUBE_POINTS, scrap_points])
    scrap = np.array([[8, 9, 10], [8, 10, 9]])  # one triangle and its back: closed, no volume
    faces, dropped = drop_flat_shells(points, np.vstack([CUBE_FACES, scrap]))
    assert dropped == 1 and np.array_equal(faces, CUBE_FACES)
    faces, dropped = drop_flat_shells(scrap_points, scrap - 8)  # nothing but a scrap: kept, refused later
    assert dropped == 0 and len(faces) == 2
