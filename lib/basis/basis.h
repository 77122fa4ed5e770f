#pragma once
// Basis: the functions an element's radiosity is expanded in. Order M gives M² coefficients
// per colour channel on a quad element (tensor products of M 1D functions). The refiner and
// solver only see this interface: push (parent → child), pull (children → parent),
// evaluation, and the coupling block of a link.
//
// Coefficients are per element and normalized over the element's own parameter square, so a
// constant function has coefficient 0 equal to its value on every element.

#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <vector>

#include "geometry/polygon.h"
#include "kernel/quadrature.h"

namespace wavelux {

class Basis {
  public:
    virtual ~Basis() = default;
    virtual std::string_view name() const = 0;
    // Functions per parametric direction (1 for Haar).
    virtual int order() const = 0;
    // Coefficients per channel on one element.
    int size() const { return order() * order(); }

    // Expresses the parent's function on child `child` (0..3, or 0..1 for a segment; see
    // Polygon::Subdivide) of an element with `vertex_count` vertices: child = push(parent).
    // One channel.
    virtual void Push(int vertex_count, int child, std::span<const float> parent,
                      std::span<float> child_coeffs) const = 0;
    // Projects the children's functions back onto the parent: parent = pull(children), one
    // entry per child (Polygon::ChildCount: 4, or 2 for a segment) in `children` and
    // `child_area`. Areas (lengths for segments) let constant bases weight by true area on
    // non-parallelogram quads.
    virtual void Pull(int vertex_count, std::span<const std::span<const float>> children,
                      std::span<const float> child_area, float parent_area,
                      std::span<float> parent) const = 0;
    // Value of the expansion at parameter (u, v) of an element with `vertex_count` vertices.
    virtual double Evaluate(int vertex_count, std::span<const float> coeffs, double u,
                            double v) const = 0;
    // Functions actually used on an element with `vertex_count` vertices (≤ size(); the rest
    // of the coefficient slots stay zero).
    virtual int FunctionCount(int vertex_count) const = 0;
    // Values of every basis function at (u, v) (size() entries, unused ones zero).
    virtual void Values(int vertex_count, double u, double v, double* out) const = 0;
    // Integration points over a source element for the non-constant source functions, with
    // their (u, v) in the source's parameters (shared by Coupling and the oracles).
    virtual void SourceRule(const Polygon& source, int order,
                            std::vector<QuadraturePoint>& out) const = 0;

    // Order of the receiver's coupling quadrature (PolygonRule). The refiner estimates the
    // visible fraction of the source over the cell of each node with shadow rays and passes
    // those fractions to Coupling(), so shadows that vary across the receiver are integrated,
    // not averaged away.
    virtual int CouplingOrder(const Polygon& receiver, const Polygon& source) const = 0;
    // Coupling block K (size()×size(), row-major receiver × source) such that the receiver's
    // gathered coefficients are E_r += K · B_s, given the visible fraction of the source from
    // each coupling point (same order as CouplingPoints()).
    virtual void Coupling(const Polygon& receiver, const Vec3& receiver_normal,
                          const Polygon& source, const Vec3& source_normal,
                          std::span<const QuadraturePoint> points,
                          std::span<const float> point_visibility,
                          std::span<float> block) const = 0;
};

// Creates a basis by name ("haar", "f2", "m2", "m3": TreeBasis); throws SettingsError for unknown
// names.
std::unique_ptr<Basis> MakeBasis(std::string_view name);
// Names MakeBasis accepts.
std::string_view BasisNames();

}  // namespace wavelux
