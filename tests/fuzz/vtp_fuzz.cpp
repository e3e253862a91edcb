// libFuzzer harness: a .vtp checked by check_vtp as `radbake view` does, and, when accepted, read
// by VTK's XML reader from memory. check_vtp promises that VTK then reads the file without a
// crash, a hang or an error, so an error from VTK on an accepted input is a finding too (abort).
#include <vtkCommand.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_file.h"
#include "mesh/errors.h"
#include "tools/view/vtp_check.h"

namespace {

class Errors : public vtkCommand {
public:
    static Errors* New() { return new Errors; }
    void Execute(vtkObject*, unsigned long, void* call_data) override {
        if (call_data != nullptr && message.empty()) message = static_cast<const char*>(call_data);
    }
    std::string message;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(radbake_fuzz::as_text(data, size));
    try {
        radbake::tools::check_vtp(bytes, "fuzz.vtp");
    } catch (const radbake::InputError&) {
        return 0;
    }
    vtkObject::GlobalWarningDisplayOff();
    vtkNew<vtkXMLPolyDataReader> reader;
    vtkNew<Errors> errors, parser_errors;
    reader->AddObserver(vtkCommand::ErrorEvent, errors);
    reader->SetParserErrorObserver(parser_errors);
    reader->ReadFromInputStringOn();
    reader->SetInputString(bytes);
    reader->Update();
    const std::string error =
        !parser_errors->message.empty() ? parser_errors->message : errors->message;
    if (!error.empty() || reader->GetErrorCode() != 0) {
        std::fprintf(stderr, "check_vtp accepted a file VTK cannot read: %s\n", error.c_str());
        std::abort();
    }
    return 0;
}
