#include <gtest/gtest.h>
#include "outlets/label_outlets.h"
TEST(Label, Placeholder) {}
