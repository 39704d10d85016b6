// shape_terra.hpp: header-only C++17 wrapper over the C interface (shape_terra.h).
//
// RAII handles (move-only, freed on destruction), exceptions carrying the status and the
// library's message, and a progress callback taking any callable. Thread safety is that of the
// C types: a mesh and a report may be shared by threads; params must not be modified while
// another thread uses them.
//
//   shape_terra::mesh m = shape_terra::mesh::read("part.stl");
//   shape_terra::params p;
//   p.eigenpairs(200).seed(7);
//   shape_terra::report r = shape_terra::recognize(m, p, [](std::string_view stage, double f) {
//       std::fprintf(stderr, "\r%s %3.0f%%", std::string(stage).c_str(), 100 * f);
//       return true; // false cancels
//   });
//   for (std::size_t i = 0; i < r.feature_count(); ++i) { shape_terra::feature f = r.feature(i); }
#ifndef SHAPE_TERRA_HPP
#define SHAPE_TERRA_HPP

#include "shape_terra.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shape_terra {

/// A failed call: the C status and the library's message (st_last_error at the time).
class error : public std::runtime_error {
public:
    error(st_status status, const std::string &message)
        : std::runtime_error(message), status_(status) {}
    /// The C status (never ST_OK).
    st_status status() const noexcept { return status_; }

private:
    st_status status_;
};

namespace detail {
inline void check(st_status s) {
    if (s != ST_OK) {
        throw error(s, st_last_error());
    }
}
struct mesh_deleter {
    void operator()(st_mesh *m) const noexcept { st_mesh_free(m); }
};
struct params_deleter {
    void operator()(st_params *p) const noexcept { st_params_free(p); }
};
struct report_deleter {
    void operator()(st_report *r) const noexcept { st_report_free(r); }
};
inline std::array<double, 3> vec3(const st_report *r, std::size_t i,
                                  st_status (*get)(const st_report *, std::size_t, double *)) {
    std::array<double, 3> v{};
    check(get(r, i, v.data()));
    return v;
}
} // namespace detail

/// Version of the library ("MAJOR.MINOR.PATCH").
inline std::string version() { return st_version(); }

/// A validated triangle mesh.
class mesh {
public:
    /// Reads a mesh file (STL, PLY, OBJ, OFF, Nastran bulk data).
    static mesh read(const std::string &path) {
        st_mesh *m = nullptr;
        detail::check(st_mesh_read(path.c_str(), &m));
        return mesh(m);
    }
    /// Copies `3 n_vertices` coordinates and `3 n_triangles` 0-based indices.
    static mesh from_arrays(const double *xyz, std::size_t n_vertices, const std::uint32_t *tri,
                            std::size_t n_triangles) {
        st_mesh *m = nullptr;
        detail::check(st_mesh_from_arrays(xyz, n_vertices, tri, n_triangles, &m));
        return mesh(m);
    }
    /// Copies flat arrays; their sizes must be multiples of 3.
    static mesh from_arrays(const std::vector<double> &xyz, const std::vector<std::uint32_t> &tri) {
        if (xyz.size() % 3 != 0 || tri.size() % 3 != 0) {
            throw error(ST_ERR_INVALID_ARGUMENT, "array sizes must be multiples of 3");
        }
        return from_arrays(xyz.data(), xyz.size() / 3, tri.data(), tri.size() / 3);
    }
    std::size_t vertex_count() const noexcept { return st_mesh_vertex_count(p_.get()); }
    std::size_t triangle_count() const noexcept { return st_mesh_triangle_count(p_.get()); }
    /// The coordinates, 3 per vertex, owned by the mesh.
    const double *positions() const noexcept { return st_mesh_positions(p_.get()); }
    /// The triangles, 3 indices each, owned by the mesh.
    const std::uint32_t *triangles() const noexcept { return st_mesh_triangles(p_.get()); }
    const st_mesh *get() const noexcept { return p_.get(); }

private:
    explicit mesh(st_mesh *m) : p_(m) {}
    std::unique_ptr<st_mesh, detail::mesh_deleter> p_;
};

/// Recognition parameters, starting from the defaults; setters chain and throw on a value out
/// of range (leaving the object unchanged).
class params {
public:
    params() : p_(st_params_default()) {
        if (!p_) {
            throw error(ST_ERR_INTERNAL, st_last_error());
        }
    }
    params &eigenpairs(std::size_t n) { return set(st_params_set_eigenpairs(p_.get(), n)); }
    params &eigen_tol(double tol) { return set(st_params_set_eigen_tol(p_.get(), tol)); }
    params &time_range(double t_min, double t_max, double t_step) {
        return set(st_params_set_time_range(p_.get(), t_min, t_max, t_step));
    }
    params &mu(double mu) { return set(st_params_set_mu(p_.get(), mu)); }
    params &similarity(double s) { return set(st_params_set_similarity(p_.get(), s)); }
    params &similarity_levels(const std::vector<double> &levels) {
        return set(st_params_set_similarity_levels(p_.get(), levels.data(), levels.size()));
    }
    /// 0 picks 1/50 of the bounding-box diagonal.
    params &edge_length(double l) { return set(st_params_set_edge_length(p_.get(), l)); }
    params &refine(st_refine r) { return set(st_params_set_refine(p_.get(), static_cast<int32_t>(r))); }
    params &intrinsic_delaunay(bool on) {
        return set(st_params_set_intrinsic_delaunay(p_.get(), on));
    }
    params &seed(std::uint64_t s) { return set(st_params_set_seed(p_.get(), s)); }
    /// An empty vector clears the region (whole mesh).
    params &region(const std::vector<std::uint32_t> &vertices) {
        return set(st_params_set_region(p_.get(), vertices.empty() ? nullptr : vertices.data(),
                                        vertices.size()));
    }
    params &method(st_method m) { return set(st_params_set_method(p_.get(), static_cast<int32_t>(m))); }
    params &skip_heat(bool on) { return set(st_params_set_skip_heat(p_.get(), on)); }
    /// Sets any parameters from a JSON object of names and values (the names of the report's
    /// `params`), e.g. `{"eigenpairs": 100, "refine": "never"}`: all or nothing.
    params &set_json(const std::string &object) {
        return set(st_params_set_json(p_.get(), object.c_str()));
    }
    /// Sets one parameter by name from its JSON text (`"300"`, `"1e-4"`, `"\"never\""`).
    params &set(std::string_view name, std::string_view json_value) {
        std::string object = "{\"";
        object.append(name).append("\": ").append(json_value).append("}");
        return set_json(object);
    }
    /// Every parameter with its value, as a JSON object (the defaults on a new `params`).
    std::string json() const { return st_params_json(p_.get()); }
    const st_params *get() const noexcept { return p_.get(); }

private:
    params &set(st_status s) {
        detail::check(s);
        return *this;
    }
    std::unique_ptr<st_params, detail::params_deleter> p_;
};

/// One recognized feature, copied out of a report.
struct feature {
    std::size_t id = 0;
    st_feature_kind kind = ST_FEATURE_OTHER;
    std::string kind_name;
    bool through = false;
    std::array<double, 3> direction{};
    double height = 0;
    std::array<double, 3> centroid{};
    std::array<double, 3> base_point{};
    std::string shape;
    double area = 0;
    double confidence = 0;
    std::vector<std::uint32_t> vertices;
    /// The host's shape ("plane", "cylinder", ...; empty when the method reports none).
    std::string host_shape;
    /// The host's axis (a cylinder's; a cone's, from its apex into it), when it has one.
    std::optional<std::array<double, 3>> host_axis;
    /// The host's radius (a cylinder's or sphere's; a cone's at the base point), when it has
    /// one.
    std::optional<double> host_radius;
    /// A cone host's apex.
    std::optional<std::array<double, 3>> host_apex;
    /// A cone host's half-angle, degrees.
    std::optional<double> host_half_angle_deg;
    /// The id of the feature this one lies in or on, or -1.
    std::int64_t parent = -1;
    /// Wall taper in degrees, when the report gives it.
    std::optional<double> draft_deg;
    /// One edge treatment (fillet or chamfer) of the feature.
    struct blend {
        st_blend_edge edge;
        st_blend_kind kind;
        double size;
    };
    std::vector<blend> blends;
    /// The machining class (report-v1 `class`), when the report gives one.
    std::optional<st_feature_class> feature_class;
    /// Its name ("hole", "slot", ...; empty when the report gives none).
    std::string class_name;
    /// Slots and steps: how many ends break out through the stock, when the report says.
    std::optional<std::uint32_t> open_ends;
    /// A hole's machining measures (report-v1 `hole`), lengths in the report's units.
    struct hole_info {
        st_hole_type type;
        std::string type_name;
        st_hole_bottom bottom;
        double diameter;
        double depth;
        /// A drill point's included angle, degrees.
        std::optional<double> tip_angle_deg;
        /// The counterbore it lies under: diameter and depth.
        std::optional<std::array<double, 2>> counterbore;
        /// Its countersink: diameter and included angle (degrees).
        std::optional<std::array<double, 2>> countersink;
        /// The standard size it matches ("M6 clearance (medium)"), empty when none.
        std::string standard;
    };
    std::optional<hole_info> hole;
    /// Kinds chamfer and fillet: size (leg or radius), length along the edge, angle (degrees)
    /// between the faces it joins.
    struct edge_blend_info {
        double size;
        double length;
        double angle_deg;
    };
    std::optional<edge_blend_info> edge_blend;
    /// The input triangles by role (report-v1 `triangles`), when the report gives them.
    struct triangles_by_role {
        std::vector<std::uint32_t> wall, floor, cap, blend;
    };
    std::optional<triangles_by_role> triangles;
};

/// The stock the features are cut from or stand on (report-v1 `base`).
struct base {
    st_base_kind kind = ST_BASE_OTHER;
    std::string kind_name;
    /// Extrusion direction or turning axis (unit).
    std::array<double, 3> direction{};
    /// Extent along `direction`, in the report's units.
    double height = 0;
    std::string shape;
    double area = 0;
    std::vector<std::uint32_t> side, end;
};

/// Features that repeat (report-v1 `patterns`).
struct pattern {
    std::string kind;
    std::size_t count = 0;
    std::vector<std::size_t> features;
};

/// A recognition's report.
class report {
public:
    /// A report read back from its report-v1 JSON (a saved `--json` file, `json()` of another
    /// report); throws `error` (ST_ERR_PARSE) for text that is no report.
    static report from_json(const std::string &text) {
        st_report *r = nullptr;
        detail::check(st_report_from_json(text.c_str(), &r));
        return report(r);
    }
    /// report-v1 JSON, owned by the report.
    std::string_view json() const noexcept { return st_report_json(p_.get()); }
    std::size_t feature_count() const noexcept { return st_report_feature_count(p_.get()); }
    /// Feature `i`, copied; throws for `i >= feature_count()`.
    shape_terra::feature feature(std::size_t i) const {
        const st_report *r = p_.get();
        shape_terra::feature f;
        f.id = i;
        detail::check(st_report_feature_kind(r, i, &f.kind));
        f.kind_name = st_report_feature_kind_name(r, i);
        detail::check(st_report_feature_through(r, i, &f.through));
        f.direction = detail::vec3(r, i, st_report_feature_direction);
        detail::check(st_report_feature_height(r, i, &f.height));
        f.centroid = detail::vec3(r, i, st_report_feature_centroid);
        f.base_point = detail::vec3(r, i, st_report_feature_base_point);
        f.shape = st_report_feature_shape(r, i);
        detail::check(st_report_feature_area(r, i, &f.area));
        detail::check(st_report_feature_confidence(r, i, &f.confidence));
        const std::uint32_t *v = nullptr;
        std::size_t n = 0;
        detail::check(st_report_feature_vertices(r, i, &v, &n));
        f.vertices.assign(v, v + n);
        f.host_shape = st_report_feature_host_shape(r, i);
        {
            std::array<double, 3> axis{};
            bool has = false;
            detail::check(st_report_feature_host_axis(r, i, axis.data(), &has));
            if (has) {
                f.host_axis = axis;
            }
            double radius = 0;
            detail::check(st_report_feature_host_radius(r, i, &radius, &has));
            if (has) {
                f.host_radius = radius;
            }
            detail::check(st_report_feature_host_apex(r, i, axis.data(), &has));
            if (has) {
                f.host_apex = axis;
            }
            detail::check(st_report_feature_host_half_angle(r, i, &radius, &has));
            if (has) {
                f.host_half_angle_deg = radius;
            }
        }
        detail::check(st_report_feature_parent(r, i, &f.parent));
        double draft = 0;
        bool known = false;
        detail::check(st_report_feature_draft(r, i, &draft, &known));
        if (known) {
            f.draft_deg = draft;
        }
        std::size_t nb = 0;
        detail::check(st_report_feature_blend_count(r, i, &nb));
        for (std::size_t k = 0; k < nb; ++k) {
            feature::blend b{};
            detail::check(st_report_feature_blend(r, i, k, &b.edge, &b.kind, &b.size));
            f.blends.push_back(b);
        }
        machining(r, i, f);
        return f;
    }
    /// The stock, when the report gives it.
    std::optional<shape_terra::base> base() const {
        const st_report *r = p_.get();
        shape_terra::base b;
        bool known = false;
        detail::check(st_report_base(r, &b.kind, b.direction.data(), &b.height, &known));
        if (!known) {
            return std::nullopt;
        }
        b.kind_name = st_report_base_kind_name(r);
        b.shape = st_report_base_shape(r);
        detail::check(st_report_base_area(r, &b.area, &known));
        b.side = base_triangles(ST_BASE_SIDE);
        b.end = base_triangles(ST_BASE_END);
        return b;
    }
    /// The patterns of repeating features (empty when none).
    std::vector<shape_terra::pattern> patterns() const {
        const st_report *r = p_.get();
        std::size_t n = 0;
        detail::check(st_report_pattern_count(r, &n));
        std::vector<shape_terra::pattern> out(n);
        for (std::size_t k = 0; k < n; ++k) {
            out[k].kind = st_report_pattern_kind(r, k);
            const std::size_t *ids = nullptr;
            std::size_t m = 0;
            detail::check(st_report_pattern_features(r, k, &ids, &m, &out[k].count));
            out[k].features.assign(ids, ids + m);
        }
        return out;
    }
    /// What the tool assumed or repaired, one sentence each.
    std::vector<std::string> warnings() const {
        std::size_t n = 0;
        detail::check(st_report_warning_count(p_.get(), &n));
        std::vector<std::string> out;
        for (std::size_t k = 0; k < n; ++k) {
            out.emplace_back(st_report_warning(p_.get(), k));
        }
        return out;
    }
    /// Per input vertex: its feature id, or -1.
    std::vector<std::int32_t> labels() const {
        const std::int32_t *l = nullptr;
        std::size_t n = 0;
        detail::check(st_report_labels(p_.get(), &l, &n));
        return std::vector<std::int32_t>(l, l + n);
    }
    const st_report *get() const noexcept { return p_.get(); }

private:
    // The optional machining fields of feature `i` (report-v1 "Machining class, surfaces and
    // base") into `f`.
    void machining(const st_report *r, std::size_t i, shape_terra::feature &f) const {
        bool known = false;
        st_feature_class c = ST_CLASS_OTHER;
        detail::check(st_report_feature_class(r, i, &c, &known));
        if (known) {
            f.feature_class = c;
            f.class_name = st_report_feature_class_name(r, i);
        }
        std::uint32_t ends = 0;
        detail::check(st_report_feature_open_ends(r, i, &ends, &known));
        if (known) {
            f.open_ends = ends;
        }
        feature::hole_info h{};
        detail::check(st_report_feature_hole(r, i, &h.type, &h.bottom, &h.diameter, &h.depth, &known));
        if (known) {
            h.type_name = st_report_feature_hole_type_name(r, i);
            double a = 0, b = 0;
            detail::check(st_report_feature_hole_tip_angle(r, i, &a, &known));
            if (known) {
                h.tip_angle_deg = a;
            }
            detail::check(st_report_feature_hole_counterbore(r, i, &a, &b, &known));
            if (known) {
                h.counterbore = std::array<double, 2>{a, b};
            }
            detail::check(st_report_feature_hole_countersink(r, i, &a, &b, &known));
            if (known) {
                h.countersink = std::array<double, 2>{a, b};
            }
            const char *standard = st_report_feature_hole_standard(r, i);
            h.standard = standard ? standard : "";
            f.hole = h;
        }
        feature::edge_blend_info e{};
        detail::check(st_report_feature_edge_blend(r, i, &e.size, &e.length, &e.angle_deg, &known));
        if (known) {
            f.edge_blend = e;
        }
        const std::uint32_t *t = nullptr;
        std::size_t n = 0;
        detail::check(st_report_feature_triangles(r, i, ST_ROLE_WALL, &t, &n));
        if (t != nullptr) {
            feature::triangles_by_role by;
            std::vector<std::uint32_t> *lists[] = {&by.wall, &by.floor, &by.cap, &by.blend};
            for (std::int32_t role = ST_ROLE_WALL; role <= ST_ROLE_BLEND; ++role) {
                detail::check(st_report_feature_triangles(r, i, role, &t, &n));
                lists[role]->assign(t, t + n);
            }
            f.triangles = std::move(by);
        }
    }
    std::vector<std::uint32_t> base_triangles(st_base_role role) const {
        const std::uint32_t *t = nullptr;
        std::size_t n = 0;
        detail::check(st_report_base_triangles(p_.get(), role, &t, &n));
        return t ? std::vector<std::uint32_t>(t, t + n) : std::vector<std::uint32_t>{};
    }
    friend report recognize(const mesh &, const params *,
                            const std::function<bool(std::string_view, double)> &);
    explicit report(st_report *r) : p_(r) {}
    std::unique_ptr<st_report, detail::report_deleter> p_;
};

/// Progress: gets the stage name and the fraction done; returns false to cancel.
using progress_fn = std::function<bool(std::string_view stage, double fraction)>;

namespace detail {
struct progress_context {
    const progress_fn *fn;
    std::exception_ptr thrown;
};
// The C callback: an exception from the host's callable must not cross the C library, so it
// is kept, the run cancelled, and the exception rethrown once st_recognize has returned.
extern "C" inline int progress_trampoline(void *user, const char *stage, double fraction) {
    auto *ctx = static_cast<progress_context *>(user);
    try {
        return (*ctx->fn)(stage, fraction) ? 0 : 1;
    } catch (...) {
        ctx->thrown = std::current_exception();
        return 1;
    }
}
} // namespace detail

/// Recognizes the features of `m`; `p` NULL means the defaults. Throws `error` (status
/// ST_ERR_CANCELLED when the progress callable returned false), or rethrows what the callable
/// threw.
inline report recognize(const mesh &m, const params *p, const progress_fn &progress) {
    st_report *r = nullptr;
    detail::progress_context ctx{&progress, nullptr};
    st_status s = st_recognize(m.get(), p ? p->get() : nullptr,
                               progress ? detail::progress_trampoline : nullptr, &ctx, &r);
    if (ctx.thrown) {
        st_report_free(r);
        std::rethrow_exception(ctx.thrown);
    }
    detail::check(s);
    return report(r);
}

inline report recognize(const mesh &m, const params &p, const progress_fn &progress = {}) {
    return recognize(m, &p, progress);
}

inline report recognize(const mesh &m) { return recognize(m, nullptr, progress_fn{}); }

} // namespace shape_terra

#endif // SHAPE_TERRA_HPP
