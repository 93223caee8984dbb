// Precompiled header shared by the CGAL translation units of geometry/ (nothing else includes it).
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>
#include <Eigen/Core>
