#include "problems/problem.hpp"
