// See checks.h.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Weights/barycentric_region_weights.h>
#include <CGAL/Weights/cotangent_weights.h>
#include <CGAL/Weights/mixed_voronoi_region_weights.h>

#include "shape-terra/cpp/cxx/checks.h"
#include "shape-terra/tests/cxx_checks.rs.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace st_cxx {

namespace {
struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
};
typedef OpenMesh::TriMesh_ArrayKernelT<Traits> OmMesh;

typedef CGAL::Simple_cartesian<double> K;
typedef K::Point_3 Point;
typedef CGAL::Surface_mesh<Point> SurfaceMesh;

// cot of the angle at `apex` of the triangle (apex, a, b), with the kernel's vector algebra.
double cot_at(const Point &apex, const Point &a, const Point &b) {
    const K::Vector_3 u = a - apex;
    const K::Vector_3 v = b - apex;
    const double cross = std::sqrt(CGAL::cross_product(u, v).squared_length());
    return (u * v) / cross;
}
} // namespace

MeshArrays openmesh_read(rust::Str path) {
    OmMesh m;
    OpenMesh::IO::Options options;
    const std::string p(path.data(), path.size());
    if (!OpenMesh::IO::read_mesh(m, p, options)) {
        throw std::runtime_error("OpenMesh cannot read " + p);
    }
    MeshArrays out;
    for (auto vh : m.vertices()) {
        const auto &q = m.point(vh);
        out.positions.push_back(q[0]);
        out.positions.push_back(q[1]);
        out.positions.push_back(q[2]);
    }
    for (auto fh : m.faces()) {
        for (auto vh : m.fv_range(fh)) {
            out.triangles.push_back(static_cast<std::uint32_t>(vh.idx()));
        }
    }
    return out;
}

CgalOperator cgal_operator(rust::Slice<const double> positions,
                           rust::Slice<const std::uint32_t> triangles) {
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> vi;
    for (std::size_t i = 0; i + 2 < positions.size(); i += 3) {
        vi.push_back(sm.add_vertex(Point(positions[i], positions[i + 1], positions[i + 2])));
    }
    const std::size_t n = vi.size();
    for (std::size_t f = 0; f + 2 < triangles.size(); f += 3) {
        for (int k = 0; k < 3; ++k) {
            if (triangles[f + k] >= n) {
                throw std::runtime_error("triangle index out of range");
            }
        }
        auto fi = sm.add_face(vi[triangles[f]], vi[triangles[f + 1]], vi[triangles[f + 2]]);
        if (fi == SurfaceMesh::null_face()) {
            throw std::runtime_error("CGAL::Surface_mesh refuses triangle " +
                                     std::to_string(f / 3) + " (not manifold)");
        }
    }
    CgalOperator out;
    for (auto e : sm.edges()) {
        auto h = sm.halfedge(e);
        auto o = sm.opposite(h);
        const Point &q = sm.point(sm.source(h));
        const Point &r = sm.point(sm.target(h));
        double w = 0;
        if (!sm.is_border(h) && !sm.is_border(o)) {
            // Both triangles: CGAL::Weights::cotangent_weight(t, r, p, q) is
            // 2 (cot beta + cot gamma) for the edge (q, r), t and p the opposite corners.
            const Point &t = sm.point(sm.target(sm.next(o)));
            const Point &p = sm.point(sm.target(sm.next(h)));
            w = CGAL::Weights::cotangent_weight(t, r, p, q) / 4.0;
        } else {
            auto inner = sm.is_border(h) ? o : h;
            const Point &a = sm.point(sm.source(inner));
            const Point &b = sm.point(sm.target(inner));
            const Point &apex = sm.point(sm.target(sm.next(inner)));
            w = cot_at(apex, a, b) / 2.0;
        }
        out.weights.push_back(EdgeWeight{static_cast<std::uint32_t>(sm.source(h).idx()),
                                         static_cast<std::uint32_t>(sm.target(h).idx()), -w});
    }
    std::vector<double> barycentric(n, 0.0), mixed_voronoi(n, 0.0);
    std::vector<bool> obtuse(n, false);
    for (auto f : sm.faces()) {
        std::vector<SurfaceMesh::Vertex_index> c;
        for (auto v : sm.vertices_around_face(sm.halfedge(f))) {
            c.push_back(v);
        }
        for (int k = 0; k < 3; ++k) {
            const Point &p = sm.point(c[(k + 2) % 3]);
            const Point &q = sm.point(c[k]);
            const Point &r = sm.point(c[(k + 1) % 3]);
            barycentric[c[k].idx()] += CGAL::Weights::barycentric_area(p, q, r);
            mixed_voronoi[c[k].idx()] += CGAL::Weights::mixed_voronoi_area(p, q, r);
            if (CGAL::angle(p, q, r) == CGAL::OBTUSE) {
                for (auto v : c) {
                    obtuse[v.idx()] = true;
                }
            }
        }
    }
    for (std::size_t v = 0; v < n; ++v) {
        out.barycentric.push_back(barycentric[v]);
        out.mixed_voronoi.push_back(mixed_voronoi[v]);
        out.obtuse.push_back(obtuse[v]);
    }
    return out;
}

} // namespace st_cxx
