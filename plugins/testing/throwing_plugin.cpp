// A drag law whose constructor throws for any `fail` parameter: the SDK's exception wall must turn
// it into HSDPM_E_BAD_PARAMS (ParamError) or HSDPM_E_GENERIC (anything else) with the message.
#include <stdexcept>

#include "hsdpm/sdk/plugin.hpp"

struct ThrowingDrag : hsdpm::sdk::DragLaw {
  static constexpr const char* name = "throwing_drag";
  static constexpr const char* summary = "test fixture: constructor throws";
  static constexpr const char* schema = R"({
    "type": "object",
    "properties": {"fail": {"type": "string", "enum": ["none", "param", "runtime", "int"],
                            "default": "none", "description": "what to throw"}},
    "additionalProperties": false})";
  explicit ThrowingDrag(const hsdpm::sdk::json& params) {
    const std::string fail = params.value("fail", "none");
    if (fail == "param") throw hsdpm::sdk::ParamError("/fail: asked to refuse");
    if (fail == "runtime") throw std::runtime_error("constructor failed on purpose");
    if (fail == "int") throw 42;
  }
  double f_d(const hsdpm::sdk::DragPoint&) const { return 1.0; }
};

HSDPM_PLUGIN("throwing_fixture", "0.0.1", ThrowingDrag)
