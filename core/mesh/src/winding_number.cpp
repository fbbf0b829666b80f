// winding_number.cpp — the winding-number hierarchy: build, far-field
// moments, queries (host).
#include "vdbvox/mesh/winding_number.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/uninitialized_allocator.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace vdbvox {

namespace {

constexpr uint32_t kLeafSize = 4;
constexpr double kFourPi = 4.0 * 3.14159265358979323846;

/// One BVH node.  Internal nodes: the left child follows at index + 1, the
/// right one at `right`.  Leaves: elements [first, first + count).
struct Node {
    DVec3 lo, hi;     ///< bounds of the elements, for rays
    DVec3 centre;     ///< area-weighted centroid (the expansion point)
    double radius;    ///< every point of every element lies within this of `centre`
    double area;      ///< sum of element areas
    DVec3 dipole;     ///< sum of area * normal
    double moment[9]; ///< M_ij: sum of normal_i * integral (x - centre)_j dA, row-major
    /// T_ijk: sum of normal_i * integral (x - centre)_j (x - centre)_k dA;
    /// symmetric in j, k, stored as 6 per i (xx, xy, xz, yy, yz, zz).
    double second[18];
    uint32_t first = 0, count = 0, right = 0;
};

constexpr int kPair[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}}; ///< (j, k) -> index into a symmetric 6

/// Solid angle of triangle (a, b, c) seen from the origin, over 4 pi
/// (van Oosterom and Strackee 1983).
double triangleWinding(const DVec3& a, const DVec3& b, const DVec3& c)
{
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double num = glm::dot(a, glm::cross(b, c));
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    if (num == 0.0 && den <= 0.0) return 0.0; // q on the triangle's plane (or on the triangle)
    return 2.0 * std::atan2(num, den) / kFourPi;
}

} // namespace

struct WindingNumber::Impl {
    bool points = false;
    /// Triangles: 3 corners per element; points: the position.  In leaf order.
    UninitializedVector<DVec3> corners;
    UninitializedVector<DVec3> areaNormals; ///< per element: area * unit normal
    /// Sized without a serial zero fill (tens of MB for big meshes): the
    /// parallel build writes each slot it uses, computeMoments the rest of it.
    UninitializedVector<Node> nodes;

    DVec3 centroid(size_t e) const
    {
        return points ? corners[e] : (corners[3 * e] + corners[3 * e + 1] + corners[3 * e + 2]) / 3.0;
    }

    /// Builds the hierarchy over elements already stored in `corners` /
    /// `areaNormals`, reordering them into leaf order.
    void build()
    {
        const size_t n = areaNormals.size();
        VDBVOX_CHECK(n < size_t(1) << 31, "too many elements for a winding-number hierarchy: ", n);
        // Each element with its centroid beside it: the splits compare
        // centroids, and reading them through an index costs a cache miss
        // per comparison.
        UninitializedVector<Element> order(n);
        tbb::parallel_for(size_t(0), n, [&](size_t e) { order[e] = {centroid(e), uint32_t(e)}; });
        // The shape of a median-split tree depends only on the element
        // counts, so every subtree's node slots are known in advance and the
        // two halves build in parallel.  (A node whose centroids all
        // coincide stops early as a leaf; the slots its subtree would have
        // taken stay unused and unreached.)
        nodes.resize(n > 0 ? subtreeSize(n) : 0);
        if (n > 0) buildNode(order, 0, uint32_t(n), 0);
        // Elements into leaf order, so leaves read contiguous memory.
        const size_t per = points ? 1 : 3;
        UninitializedVector<DVec3> c2(corners.size()), an2(n);
        tbb::parallel_for(size_t(0), n, [&](size_t i) {
            const size_t from = order[i].index;
            for (size_t k = 0; k < per; ++k) c2[per * i + k] = corners[per * from + k];
            an2[i] = areaNormals[from];
        });
        corners.swap(c2);
        areaNormals.swap(an2);
        if (!nodes.empty()) computeMoments(0);
    }

    static size_t subtreeSize(size_t n) { return n <= kLeafSize ? 1 : 1 + subtreeSize(n / 2) + subtreeSize(n - n / 2); }

    struct Element {
        DVec3 centroid;
        uint32_t index; ///< into corners / areaNormals as given
    };

    void buildNode(UninitializedVector<Element>& order, uint32_t first, uint32_t end, uint32_t index)
    {
        DVec3 clo(std::numeric_limits<double>::infinity()), chi(-std::numeric_limits<double>::infinity());
        for (uint32_t i = first; i < end; ++i) {
            clo = glm::min(clo, order[i].centroid);
            chi = glm::max(chi, order[i].centroid);
        }
        const DVec3 span = chi - clo;
        if (end - first <= kLeafSize || std::max({span.x, span.y, span.z}) == 0.0) {
            nodes[index].first = first;
            nodes[index].count = end - first;
            nodes[index].right = 0;
            return;
        }
        const int axis = span.x >= span.y && span.x >= span.z ? 0 : (span.y >= span.z ? 1 : 2);
        const uint32_t mid = first + (end - first) / 2;
        std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + end,
                         [axis](const Element& a, const Element& b) { return a.centroid[axis] < b.centroid[axis]; });
        const uint32_t right = index + 1 + uint32_t(subtreeSize(mid - first));
        nodes[index].first = 0;
        nodes[index].count = 0; // internal
        nodes[index].right = right;
        auto left = [&] { buildNode(order, first, mid, index + 1); };
        auto rightHalf = [&] { buildNode(order, mid, end, right); };
        if (end - first > 1u << 14) tbb::parallel_invoke(left, rightHalf);
        else {
            left();
            rightHalf();
        }
    }

    /// Bottom-up: bounds, area, dipole, centre, moment and radius.
    void computeMoments(uint32_t index)
    {
        Node& node = nodes[index];
        node.lo = DVec3(std::numeric_limits<double>::infinity());
        node.hi = -node.lo;
        node.area = 0.0;
        node.dipole = DVec3(0.0);
        std::fill(std::begin(node.moment), std::end(node.moment), 0.0);
        std::fill(std::begin(node.second), std::end(node.second), 0.0);
        const size_t per = points ? 1 : 3;
        if (node.count > 0) {
            DVec3 weighted(0.0);
            for (uint32_t e = node.first; e < node.first + node.count; ++e) {
                for (size_t k = 0; k < per; ++k) {
                    node.lo = glm::min(node.lo, corners[per * e + k]);
                    node.hi = glm::max(node.hi, corners[per * e + k]);
                }
                const double a = glm::length(areaNormals[e]);
                node.area += a;
                node.dipole += areaNormals[e];
                weighted += a * centroid(e);
            }
            node.centre = node.area > 0.0 ? weighted / node.area : (node.lo + node.hi) * 0.5;
            double r2 = 0.0;
            for (uint32_t e = node.first; e < node.first + node.count; ++e) {
                const DVec3 d = centroid(e) - node.centre;
                const DVec3& an = areaNormals[e];
                const double a = glm::length(an);
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j) node.moment[3 * i + j] += an[i] * d[j];
                // The element's second moment about the centre: a point has
                // a d d^T; a triangle (a / 12) (sum d_v d_v^T + (sum d_v)(sum d_v)^T).
                double S[6] = {0, 0, 0, 0, 0, 0};
                if (points) {
                    for (int j = 0; j < 3; ++j)
                        for (int k = j; k < 3; ++k) S[kPair[j][k]] = a * d[j] * d[k];
                } else {
                    DVec3 sum(0.0);
                    for (size_t v = 0; v < 3; ++v) {
                        const DVec3 dv = corners[3 * e + v] - node.centre;
                        sum += dv;
                        for (int j = 0; j < 3; ++j)
                            for (int k = j; k < 3; ++k) S[kPair[j][k]] += dv[j] * dv[k];
                    }
                    for (int j = 0; j < 3; ++j)
                        for (int k = j; k < 3; ++k) S[kPair[j][k]] = a / 12.0 * (S[kPair[j][k]] + sum[j] * sum[k]);
                }
                if (a > 0.0)
                    for (int i = 0; i < 3; ++i)
                        for (int jk = 0; jk < 6; ++jk) node.second[6 * i + jk] += an[i] / a * S[jk];
                for (size_t k = 0; k < per; ++k) {
                    const DVec3 v = corners[per * e + k] - node.centre;
                    r2 = std::max(r2, glm::dot(v, v));
                }
            }
            node.radius = std::sqrt(r2);
            return;
        }
        const uint32_t l = index + 1, r = node.right;
        if (r - l > 1u << 12) tbb::parallel_invoke([&] { computeMoments(l); }, [&] { computeMoments(r); });
        else {
            computeMoments(l);
            computeMoments(r);
        }
        Node& self = nodes[index]; // (no reallocation happens, but keep the reference fresh)
        const Node &L = nodes[l], &R = nodes[r];
        self.lo = glm::min(L.lo, R.lo);
        self.hi = glm::max(L.hi, R.hi);
        self.area = L.area + R.area;
        self.dipole = L.dipole + R.dipole;
        self.centre = self.area > 0.0 ? (L.area * L.centre + R.area * R.centre) / self.area : (self.lo + self.hi) * 0.5;
        // Shift each child's moments to the new centre (u' = u + delta):
        // M' = M + N delta^T, T'_ijk = T_ijk + M_ij delta_k + M_ik delta_j + N_i delta_j delta_k.
        const DVec3 dl = L.centre - self.centre, dr = R.centre - self.centre;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
                self.moment[3 * i + j] =
                    L.moment[3 * i + j] + L.dipole[i] * dl[j] + R.moment[3 * i + j] + R.dipole[i] * dr[j];
            for (int j = 0; j < 3; ++j)
                for (int k = j; k < 3; ++k) {
                    auto shifted = [&](const Node& c, const DVec3& d) {
                        return c.second[6 * i + kPair[j][k]] + c.moment[3 * i + j] * d[k] + c.moment[3 * i + k] * d[j] +
                               c.dipole[i] * d[j] * d[k];
                    };
                    self.second[6 * i + kPair[j][k]] = shifted(L, dl) + shifted(R, dr);
                }
        }
        // The smaller of two valid radii: through the children, or to the box's farthest corner.
        const double viaChildren = std::max(glm::length(dl) + L.radius, glm::length(dr) + R.radius);
        const DVec3 far = glm::max(glm::abs(self.lo - self.centre), glm::abs(self.hi - self.centre));
        self.radius = std::min(viaChildren, glm::length(far));
    }

    double leafSum(const Node& node, const DVec3& q) const
    {
        double w = 0.0;
        if (points) {
            for (uint32_t e = node.first; e < node.first + node.count; ++e) {
                const DVec3 y = corners[e] - q;
                const double r2 = glm::dot(y, y);
                if (r2 > 0.0) w += glm::dot(y, areaNormals[e]) / (kFourPi * r2 * std::sqrt(r2));
            }
        } else {
            for (uint32_t e = node.first; e < node.first + node.count; ++e)
                w += triangleWinding(corners[3 * e] - q, corners[3 * e + 1] - q, corners[3 * e + 2] - q);
        }
        return w;
    }
};

WindingNumber::WindingNumber(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
WindingNumber::WindingNumber(WindingNumber&&) noexcept = default;
WindingNumber& WindingNumber::operator=(WindingNumber&&) noexcept = default;
WindingNumber::~WindingNumber() = default;

WindingNumber WindingNumber::fromTriangles(const std::vector<DVec3>& positions,
                                           const std::vector<std::array<uint32_t, 3>>& triangles)
{
    auto impl = std::make_unique<Impl>();
    impl->corners.reserve(3 * triangles.size());
    impl->areaNormals.reserve(triangles.size());
    for (const auto& t : triangles) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
        const DVec3 &a = positions[t[0]], &b = positions[t[1]], &c = positions[t[2]];
        impl->corners.insert(impl->corners.end(), {a, b, c});
        impl->areaNormals.push_back(0.5 * glm::cross(b - a, c - a));
    }
    impl->build();
    return WindingNumber(std::move(impl));
}

WindingNumber WindingNumber::fromPoints(const std::vector<DVec3>& positions, const std::vector<DVec3>& normals,
                                        const std::vector<double>& areas)
{
    VDBVOX_CHECK(normals.size() == positions.size() && areas.size() == positions.size(),
                 "a point cloud's winding number needs one normal and one area per point");
    auto impl = std::make_unique<Impl>();
    impl->points = true;
    impl->corners.assign(positions.begin(), positions.end());
    impl->areaNormals.resize(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) impl->areaNormals[i] = areas[i] * normals[i];
    impl->build();
    return WindingNumber(std::move(impl));
}

WindingValue WindingNumber::evaluate(const DVec3& q, double beta) const
{
    const Impl& m = *mImpl;
    WindingValue out;
    if (m.nodes.empty()) return out;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    double w = 0.0, bound = 0.0;
    while (top > 0) {
        const Node& node = m.nodes[stack[--top]];
        const DVec3 y = node.centre - q;
        const double d2 = glm::dot(y, y);
        const double br = beta * node.radius;
        if (d2 > br * br && d2 > 0.0) {
            // Far: the dipole field's Taylor expansion to first order around
            // the centre.  f(x) = (x - q) / |x - q|^3 and its Jacobian
            // J = (|y|^2 I - 3 y y^T) / |y|^5 at x = centre.
            const double d = std::sqrt(d2), inv3 = 1.0 / (d2 * d), inv5 = inv3 / d2;
            const double* M = node.moment;
            const double trace = M[0] + M[4] + M[8];
            double yMy = 0.0;
            for (int i = 0; i < 3; ++i) yMy += y[i] * (M[3 * i] * y[0] + M[3 * i + 1] * y[1] + M[3 * i + 2] * y[2]);
            // Second order: (1/2) H_ijk T_ijk with
            // H_ijk = 15 y_i y_j y_k / |y|^7 - 3 (d_ij y_k + d_ik y_j + d_jk y_i) / |y|^5.
            const double* T = node.second;
            double yyyT = 0.0, twoB = 0.0, C = 0.0;
            for (int i = 0; i < 3; ++i) {
                const double* Ti = T + 6 * i;
                const double Ty[3] = {Ti[0] * y[0] + Ti[1] * y[1] + Ti[2] * y[2],
                                      Ti[1] * y[0] + Ti[3] * y[1] + Ti[4] * y[2],
                                      Ti[2] * y[0] + Ti[4] * y[1] + Ti[5] * y[2]};
                yyyT += y[i] * (y[0] * Ty[0] + y[1] * Ty[1] + y[2] * Ty[2]);
                twoB += 2.0 * Ty[i];
                C += y[i] * (Ti[0] + Ti[3] + Ti[5]);
            }
            const double inv7 = inv5 / d2;
            w += glm::dot(y, node.dipole) * inv3 + (trace * d2 - 3.0 * yMy) * inv5 +
                 0.5 * (15.0 * yyyT * inv7 - 3.0 * (twoB + C) * inv5);
            // The remainder: (1/6) |x - c|^3 sup|D^3 f| <= 4 r^3 / (d - r)^5 per unit area.
            const double gap = d - node.radius, gap2 = gap * gap;
            bound += 4.0 * node.area * node.radius * node.radius * node.radius / (gap2 * gap2 * gap);
        } else if (node.count > 0) {
            w += m.leafSum(node, q) * kFourPi;
        } else {
            // Near child last, so it is opened first (its terms are the large ones).
            stack[top++] = node.right;
            stack[top++] = uint32_t(&node - m.nodes.data()) + 1;
            if (top > 126) throw Error("winding-number hierarchy deeper than 126 levels");
        }
    }
    out.w = w / kFourPi;
    out.bound = bound / kFourPi;
    return out;
}

double WindingNumber::exact(const DVec3& q) const
{
    const Impl& m = *mImpl;
    double w = 0.0;
    for (const Node& node : m.nodes)
        if (node.count > 0) w += m.leafSum(node, q);
    return w;
}

uint32_t WindingNumber::rayCrossings(const DVec3& origin, const DVec3& dir, double minT) const
{
    const Impl& m = *mImpl;
    if (m.points || m.nodes.empty()) return 0;
    const DVec3 inv(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    uint32_t hits = 0;
    while (top > 0) {
        const uint32_t index = stack[--top];
        const Node& node = m.nodes[index];
        double t0 = minT, t1 = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
            double ta = (node.lo[a] - origin[a]) * inv[a], tb = (node.hi[a] - origin[a]) * inv[a];
            if (ta > tb) std::swap(ta, tb);
            if (std::isnan(ta) || std::isnan(tb)) continue; // direction parallel to a slab face through the origin
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        if (t0 > t1) continue;
        if (node.count == 0) {
            stack[top++] = node.right;
            stack[top++] = index + 1;
            if (top > 126) throw Error("winding-number hierarchy deeper than 126 levels");
            continue;
        }
        // Moeller-Trumbore.
        for (uint32_t e = node.first; e < node.first + node.count; ++e) {
            const DVec3 &a = m.corners[3 * e], e1 = m.corners[3 * e + 1] - a, e2 = m.corners[3 * e + 2] - a;
            const DVec3 p = glm::cross(dir, e2);
            const double det = glm::dot(e1, p);
            if (det == 0.0) continue;
            const double invDet = 1.0 / det;
            const DVec3 s = origin - a;
            const double u = glm::dot(s, p) * invDet;
            if (u < 0.0 || u > 1.0) continue;
            const DVec3 qv = glm::cross(s, e1);
            const double v = glm::dot(dir, qv) * invDet;
            if (v < 0.0 || u + v > 1.0) continue;
            if (glm::dot(e2, qv) * invDet > minT) ++hits;
        }
    }
    return hits;
}

size_t WindingNumber::elementCount() const
{
    return mImpl->areaNormals.size();
}
size_t WindingNumber::nodeCount() const
{
    return mImpl->nodes.size();
}
size_t WindingNumber::memoryBytes() const
{
    return mImpl->corners.capacity() * sizeof(DVec3) + mImpl->areaNormals.capacity() * sizeof(DVec3) +
           mImpl->nodes.capacity() * sizeof(Node);
}
size_t WindingNumber::estimateBytes(size_t elements)
{
    // Corners, area normals and ~2 nodes per leaf of 8, plus the build's
    // order and centroid arrays.
    return elements * (4 * sizeof(DVec3) + sizeof(DVec3) + sizeof(uint32_t)) * 2 +
           2 * (elements / kLeafSize + 1) * sizeof(Node);
}

} // namespace vdbvox
