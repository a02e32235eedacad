#include "odometry/odometry.h"
