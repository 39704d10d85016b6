// C++ half of the cxx bridge of tests/cxx_checks.rs (feature `cxx-checks`): OpenMesh's
// readers and CGAL's cotangent weights and vertex areas, for cross-checks of ours.
#pragma once
#include "rust/cxx.h"

#include <cstdint>

namespace st_cxx {
struct MeshArrays;
struct CgalOperator;

// Reads `path` with OpenMesh::IO::read_mesh into a TriMesh_ArrayKernelT with double points;
// throws (an Err on the Rust side) when OpenMesh cannot read it.
MeshArrays openmesh_read(rust::Str path);

// Builds a CGAL::Surface_mesh (Simple_cartesian<double>) and returns, for every edge, the
// off-diagonal entry W_ij = -(cot a + cot b) / 2 (one cotangent on a boundary edge), and for
// every vertex its barycentric and mixed Voronoi areas from CGAL::Weights.
CgalOperator cgal_operator(rust::Slice<const double> positions,
                           rust::Slice<const std::uint32_t> triangles);
} // namespace st_cxx
