// Basic value types shared by every module: Eigen points, sign enums.
#pragma once
#include <Eigen/Core>
#include <cstdint>

namespace ripsnav {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
using Vec2 = Vec<2>;
using Vec3 = Vec<3>;

// Result of every exact sign decision. Nobody outside geometry/ compares a determinant with 0.
enum class Sign : std::int8_t { Negative = -1, Zero = 0, Positive = 1 };

// Which side of a fence hyperplane a point lies on (orientation sign of fence vertices + point).
enum class Side : std::int8_t { Negative = -1, OnHyperplane = 0, Positive = 1 };

constexpr Side to_side(Sign s) { return static_cast<Side>(static_cast<std::int8_t>(s)); }
constexpr Side opposite(Side s) { return static_cast<Side>(-static_cast<std::int8_t>(s)); }
constexpr int to_int(Sign s) { return static_cast<int>(s); }
constexpr int to_int(Side s) { return static_cast<int>(s); }

}  // namespace ripsnav
