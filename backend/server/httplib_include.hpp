#pragma once
/// Includes cpp-httplib after Eigen: httplib.h pulls in <resolv.h>, whose macro
/// `_res` would rename a parameter of Eigen's product kernels parsed later.
/// Every server file includes httplib through this header.
#include <Eigen/Dense>

#include <httplib.h>
