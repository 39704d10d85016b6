// shape-terra-harness: reads a mesh with OpenMesh, hands it to shape-terra through
// st_mesh_from_arrays, recognizes its features with a progress line on stderr, and prints the
// report (report-v1 JSON) on stdout. It proves the C interface from a real C++ host.
//
//   shape-terra-harness MESH [--eigenpairs N] [--eigen-tol TOL] [--t-min T] [--t-max T]
//                            [--t-step T] [--mu MU]
//                            [--similarity S] [--levels A,B,...] [--refine auto|always|never]
//                            [--edge-length L] [--no-intrinsic-delaunay] [--seed N] [--quiet]
//
// The flags are those of `shape-terra recognize`. Exit status: 0 on success, 1 for a usage
// error, 2 when OpenMesh cannot read the file, 3 when recognition fails (the library's status
// and message are printed on stderr).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "shape_terra.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

// Double-precision points: OpenMesh's readers parse single precision, which a double holds
// exactly, so nothing is lost on the way to the library.
struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
};
typedef OpenMesh::TriMesh_ArrayKernelT<Traits> TriMesh;

[[noreturn]] void usage(const std::string &why) {
    std::cerr << "shape-terra-harness: " << why << "\n"
              << "usage: shape-terra-harness MESH [--eigenpairs N] [--eigen-tol TOL] "
                 "[--t-min T] [--t-max T] "
                 "[--t-step T] [--mu MU] [--similarity S] [--levels A,B,...] "
                 "[--refine auto|always|never] [--edge-length L] [--no-intrinsic-delaunay] "
                 "[--seed N] [--quiet]\n";
    std::exit(1);
}

double number(const std::string &flag, const char *text) {
    char *end = nullptr;
    double v = std::strtod(text, &end);
    if (end == text || *end != '\0') {
        usage(flag + " needs a number, got '" + text + "'");
    }
    return v;
}

std::uint64_t whole(const std::string &flag, const char *text) {
    char *end = nullptr;
    unsigned long long v = std::strtoull(text, &end, 10);
    if (end == text || *end != '\0' || text[0] == '-') {
        usage(flag + " needs a whole number, got '" + text + "'");
    }
    return v;
}

} // namespace

int main(int argc, char **argv) {
    if (argc < 2) {
        usage("no mesh given");
    }
    std::string path;
    bool quiet = false;
    try {
        shape_terra::params params;
        double t_min = 0.001, t_max = 1.0, t_step = 0.001;
        bool times = false;
        for (int i = 1; i < argc; ++i) {
            std::string a = argv[i];
            auto value = [&]() -> const char * {
                if (i + 1 >= argc) {
                    usage(a + " needs a value");
                }
                return argv[++i];
            };
            if (a == "--eigenpairs") {
                params.eigenpairs(whole(a, value()));
            } else if (a == "--eigen-tol") {
                params.eigen_tol(number(a, value()));
            } else if (a == "--t-min") {
                t_min = number(a, value());
                times = true;
            } else if (a == "--t-max") {
                t_max = number(a, value());
                times = true;
            } else if (a == "--t-step") {
                t_step = number(a, value());
                times = true;
            } else if (a == "--mu") {
                params.mu(number(a, value()));
            } else if (a == "--similarity") {
                params.similarity(number(a, value()));
            } else if (a == "--levels") {
                std::vector<double> levels;
                std::stringstream list(value());
                std::string item;
                while (std::getline(list, item, ',')) {
                    levels.push_back(number(a, item.c_str()));
                }
                params.similarity_levels(levels);
            } else if (a == "--refine") {
                std::string r = value();
                if (r == "auto") {
                    params.refine(ST_REFINE_AUTO);
                } else if (r == "always") {
                    params.refine(ST_REFINE_ALWAYS);
                } else if (r == "never") {
                    params.refine(ST_REFINE_NEVER);
                } else {
                    usage("--refine takes auto, always or never");
                }
            } else if (a == "--edge-length") {
                params.edge_length(number(a, value()));
            } else if (a == "--no-intrinsic-delaunay") {
                params.intrinsic_delaunay(false);
            } else if (a == "--seed") {
                params.seed(whole(a, value()));
            } else if (a == "--quiet") {
                quiet = true;
            } else if (!a.empty() && a[0] == '-') {
                usage("unknown flag " + a);
            } else if (path.empty()) {
                path = a;
            } else {
                usage("more than one mesh given");
            }
        }
        if (path.empty()) {
            usage("no mesh given");
        }
        if (times) {
            params.time_range(t_min, t_max, t_step);
        }

        TriMesh om;
        OpenMesh::IO::Options options;
        if (!OpenMesh::IO::read_mesh(om, path, options)) {
            std::cerr << "shape-terra-harness: " << path << ": OpenMesh cannot read this file\n";
            return 2;
        }
        std::vector<double> xyz;
        xyz.reserve(3 * om.n_vertices());
        for (auto vh : om.vertices()) {
            const auto &p = om.point(vh);
            xyz.insert(xyz.end(), {p[0], p[1], p[2]});
        }
        std::vector<std::uint32_t> tri;
        tri.reserve(3 * om.n_faces());
        for (auto fh : om.faces()) {
            for (auto vh : om.fv_range(fh)) {
                tri.push_back(static_cast<std::uint32_t>(vh.idx()));
            }
        }
        shape_terra::mesh mesh = shape_terra::mesh::from_arrays(xyz, tri);
        if (!quiet) {
            std::cerr << "shape-terra " << shape_terra::version() << ": " << path << ", "
                      << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
                      << " triangles (read by OpenMesh)\n";
        }
        shape_terra::report report = shape_terra::recognize(
            mesh, params, [quiet](std::string_view stage, double fraction) {
                if (!quiet) {
                    std::fprintf(stderr, "\r%-10.*s %3.0f%%", static_cast<int>(stage.size()),
                                 stage.data(), 100.0 * fraction);
                    std::fflush(stderr);
                }
                return true;
            });
        if (!quiet) {
            std::fprintf(stderr, "\r%-10s 100%%\n%zu features\n", "done", report.feature_count());
        }
        std::cout << report.json() << "\n";
        return 0;
    } catch (const shape_terra::error &e) {
        if (!quiet) {
            std::fputc('\n', stderr);
        }
        std::cerr << "shape-terra-harness: " << (path.empty() ? "" : path + ": ") << e.what()
                  << " (status " << static_cast<int>(e.status()) << ")\n";
        return 3;
    }
}
