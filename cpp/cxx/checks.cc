// See checks.h.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Weights/barycentric_region_weights.h>
#include <CGAL/Weights/cotangent_weights.h>
#include <CGAL/Weights/mixed_voronoi_region_weights.h>

#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing_on_point_set.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing_on_polygon_mesh.h>
#include <CGAL/linear_least_squares_fitting_3.h>
#include <CGAL/property_map.h>

#include "shape-terra/cpp/cxx/checks.h"
#include "shape-terra/tests/cxx_checks.rs.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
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

// The mesh as a CGAL::Surface_mesh, vertices and faces numbered as given.
SurfaceMesh surface_mesh(rust::Slice<const double> positions,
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
    return sm;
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
    SurfaceMesh sm = surface_mesh(positions, triangles);
    const std::size_t n = sm.number_of_vertices();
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

namespace {
namespace SD = CGAL::Shape_detection;
typedef K::Vector_3 Vector;
// The point set's items are triangle indices, with their centroids and normals in property
// maps over plain vectors. (Items holding a point and a normal by value would not do: CGAL
// 5.5's Least_squares_cylinder_fit_region::update() reads them through a transform iterator
// that returns each item by value and keeps a reference into the temporary; GCC warns
// -Wdangling-pointer. With index items the maps return references into the vectors.)
typedef std::vector<std::size_t> Items;
typedef CGAL::Pointer_property_map<Point>::const_type PointMap;
typedef CGAL::Pointer_property_map<Vector>::const_type NormalMap;
typedef SD::Polygon_mesh::One_ring_neighbor_query<SurfaceMesh> OneRing;
typedef std::vector<std::vector<std::size_t>> Regions;
typedef SD::internal::Get_sqrt<K>::Sqrt Sqrt;

// One_ring_neighbor_query without the triangles of the planar regions found first.
struct CurvedNeighbors {
    OneRing &ring;
    const std::vector<bool> &in_plane;
    void operator()(std::size_t i, std::vector<std::size_t> &out) {
        std::vector<std::size_t> all;
        ring(i, all);
        out.clear();
        for (std::size_t j : all) {
            if (!in_plane[j]) {
                out.push_back(j);
            }
        }
    }
};

// A sorting's seed order without the triangles of the planar regions (mapped to -1, which
// Region_growing skips).
template <typename SeedMap>
std::vector<std::size_t> curved_seeds(const SeedMap &order, const std::vector<bool> &in_plane) {
    std::vector<std::size_t> seeds;
    for (std::size_t i = 0; i < in_plane.size(); ++i) {
        const std::size_t s = get(order, i);
        seeds.push_back(in_plane[s] ? std::size_t(-1) : s);
    }
    return seeds;
}
typedef CGAL::Pointer_property_map<std::size_t>::type SeedMap;

// The region as triangle indices (faces are numbered as given, so index = triangle).
CgalRegion region_of(std::uint8_t kind, const std::vector<std::size_t> &faces,
                     std::vector<double> params) {
    CgalRegion r;
    r.kind = kind;
    std::vector<std::size_t> sorted(faces);
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t f : sorted) {
        r.triangles.push_back(static_cast<std::uint32_t>(f));
    }
    for (double x : params) {
        r.params.push_back(x);
    }
    return r;
}

// Least_squares_plane_fit_region::update's fit of a region: PCA of its faces' vertices (each
// counted once per face), the normal turned to agree with most of its faces.
std::vector<double> plane_params(const SurfaceMesh &sm, const std::vector<Vector> &normals,
                                 const std::vector<std::size_t> &region) {
    std::vector<Point> points;
    for (std::size_t f : region) {
        const auto face = *(sm.faces().begin() + f);
        for (auto v : sm.vertices_around_face(sm.halfedge(face))) {
            points.push_back(sm.point(v));
        }
    }
    K::Plane_3 plane;
    Point centroid;
    CGAL::linear_least_squares_fitting_3(points.begin(), points.end(), plane, centroid,
                                         CGAL::Dimension_tag<0>(), K(),
                                         CGAL::Eigen_diagonalize_traits<double, 3>());
    Vector n = plane.orthogonal_vector();
    n = n / std::sqrt(n.squared_length());
    long votes = 0;
    for (std::size_t f : region) {
        votes += (normals[f] * n > 0) ? 1 : -1;
    }
    if (votes < 0) {
        n = -n;
    }
    return {n.x(), n.y(), n.z(), n * (centroid - CGAL::ORIGIN)};
}
} // namespace

rust::Vec<CgalRegion> cgal_regions(rust::Slice<const double> positions,
                                   rust::Slice<const std::uint32_t> triangles,
                                   const CgalRegionParams &params) {
    const SurfaceMesh sm = surface_mesh(positions, triangles);
    rust::Vec<CgalRegion> out;
    if (sm.number_of_faces() == 0) {
        return out;
    }
    // Every triangle as a point with a normal: its centroid and unit normal.
    std::vector<Point> centroids;
    std::vector<Vector> normals;
    std::vector<double> areas;
    Items items;
    for (auto f : sm.faces()) {
        std::vector<Point> c;
        for (auto v : sm.vertices_around_face(sm.halfedge(f))) {
            c.push_back(sm.point(v));
        }
        items.push_back(centroids.size());
        centroids.push_back(CGAL::centroid(c[0], c[1], c[2]));
        normals.push_back(CGAL::Polygon_mesh_processing::compute_face_normal(f, sm));
        areas.push_back(std::sqrt(CGAL::squared_area(c[0], c[1], c[2])));
    }
    // Triangles of the planar regions of at least min_plane_area, left out of the curved runs.
    std::vector<bool> in_plane(items.size(), false);
    const PointMap point_map = CGAL::make_property_map(static_cast<const Point *>(centroids.data()));
    const NormalMap normal_map =
        CGAL::make_property_map(static_cast<const Vector *>(normals.data()));
    const std::size_t min_size = params.min_triangles;

    // Planes on the polygon mesh.
    {
        OneRing neighbors(sm);
        typedef SD::Polygon_mesh::Least_squares_plane_fit_region<
            K, SurfaceMesh, SurfaceMesh::Face_range, SurfaceMesh::Property_map<SurfaceMesh::Vertex_index, Point>>
            Region;
        Region region_type(sm, params.plane_distance, params.plane_angle_deg, 1, sm.points());
        SD::Polygon_mesh::Least_squares_plane_fit_sorting<
            K, SurfaceMesh, OneRing, SurfaceMesh::Face_range,
            SurfaceMesh::Property_map<SurfaceMesh::Vertex_index, Point>>
            sorting(sm, neighbors, sm.points());
        sorting.sort();
        SD::Region_growing<SurfaceMesh::Face_range, OneRing, Region, decltype(sorting.seed_map())>
            rg(sm.faces(), neighbors, region_type, sorting.seed_map());
        Regions regions;
        rg.detect(std::back_inserter(regions));
        for (const auto &r : regions) {
            out.push_back(region_of(0, r, plane_params(sm, normals, r)));
            double area = 0;
            for (std::size_t f : r) {
                area += areas[f];
            }
            if (area >= params.min_plane_area) {
                for (std::size_t f : r) {
                    in_plane[f] = true;
                }
            }
        }
    }

    // Cylinders on the triangles as a point set with normals, one-ring neighbours.
    {
        OneRing ring(sm);
        CurvedNeighbors neighbors{ring, in_plane};
        typedef SD::Point_set::Least_squares_cylinder_fit_region<K, Items, PointMap, NormalMap>
            Region;
        Region region_type(items, params.curved_distance, params.curved_angle_deg, min_size, 0.0,
                           params.max_radius, point_map, normal_map);
        SD::Point_set::Least_squares_cylinder_fit_sorting<K, Items, CurvedNeighbors, PointMap,
                                                          NormalMap>
            sorting(items, neighbors, point_map, normal_map);
        sorting.sort();
        std::vector<std::size_t> seeds = curved_seeds(sorting.seed_map(), in_plane);
        SD::Region_growing<Items, CurvedNeighbors, Region, SeedMap> rg(
            items, neighbors, region_type, CGAL::make_property_map(seeds));
        Regions regions;
        rg.detect(std::back_inserter(regions));
        std::mt19937 rng(1);
        for (const auto &r : regions) {
            // Region_type::update's fit; it pairs consecutive normals, so shuffled first as
            // update() does (with a fixed seed here).
            Items members(r);
            std::shuffle(members.begin(), members.end(), rng);
            K::Line_3 axis;
            double radius = 0;
            if (!SD::internal::cylinder_fit(members, point_map, normal_map, Sqrt(),
                                            K::Compute_squared_distance_3(), axis, radius)) {
                continue;
            }
            const Vector a = axis.to_vector() / std::sqrt(axis.to_vector().squared_length());
            const Point p = axis.point();
            out.push_back(region_of(1, r, {p.x(), p.y(), p.z(), a.x(), a.y(), a.z(), radius}));
        }
    }

    // Spheres, likewise.
    {
        OneRing ring(sm);
        CurvedNeighbors neighbors{ring, in_plane};
        typedef SD::Point_set::Least_squares_sphere_fit_region<K, Items, PointMap, NormalMap>
            Region;
        Region region_type(items, params.curved_distance, params.curved_angle_deg, min_size, 0.0,
                           params.max_radius, point_map, normal_map);
        SD::Point_set::Least_squares_sphere_fit_sorting<K, Items, CurvedNeighbors, PointMap>
            sorting(items, neighbors, point_map);
        sorting.sort();
        std::vector<std::size_t> seeds = curved_seeds(sorting.seed_map(), in_plane);
        SD::Region_growing<Items, CurvedNeighbors, Region, SeedMap> rg(
            items, neighbors, region_type, CGAL::make_property_map(seeds));
        Regions regions;
        rg.detect(std::back_inserter(regions));
        for (const auto &r : regions) {
            std::vector<Point> members;
            for (std::size_t f : r) {
                members.push_back(centroids[f]);
            }
            Point center;
            double radius = 0;
            if (!SD::internal::sphere_fit(members, Sqrt(), K::Compute_squared_distance_3(), center,
                                          radius)) {
                continue;
            }
            out.push_back(region_of(2, r, {center.x(), center.y(), center.z(), radius}));
        }
    }
    return out;
}

rust::Vec<double> cgal_cylinder_fit(rust::Slice<const double> positions,
                                    rust::Slice<const std::uint32_t> triangles,
                                    rust::Slice<const std::uint32_t> subset) {
    const SurfaceMesh sm = surface_mesh(positions, triangles);
    std::vector<Point> centroids;
    std::vector<Vector> normals;
    for (auto f : sm.faces()) {
        std::vector<Point> c;
        for (auto v : sm.vertices_around_face(sm.halfedge(f))) {
            c.push_back(sm.point(v));
        }
        centroids.push_back(CGAL::centroid(c[0], c[1], c[2]));
        normals.push_back(CGAL::Polygon_mesh_processing::compute_face_normal(f, sm));
    }
    Items members;
    for (std::uint32_t f : subset) {
        if (f >= centroids.size()) {
            throw std::runtime_error("triangle index out of range");
        }
        members.push_back(f);
    }
    std::mt19937 rng(1);
    std::shuffle(members.begin(), members.end(), rng);
    const PointMap point_map = CGAL::make_property_map(static_cast<const Point *>(centroids.data()));
    const NormalMap normal_map =
        CGAL::make_property_map(static_cast<const Vector *>(normals.data()));
    K::Line_3 axis;
    double radius = 0;
    rust::Vec<double> out;
    if (members.size() < 2 ||
        !SD::internal::cylinder_fit(members, point_map, normal_map, Sqrt(),
                                    K::Compute_squared_distance_3(), axis, radius)) {
        return out;
    }
    const Vector a = axis.to_vector() / std::sqrt(axis.to_vector().squared_length());
    const Point p = axis.point();
    for (double x : {p.x(), p.y(), p.z(), a.x(), a.y(), a.z(), radius}) {
        out.push_back(x);
    }
    return out;
}
} // namespace st_cxx
