// check_vtp (tools/view/vtp_check.cpp): every file VTK 9 writes in its modes is accepted, and
// each way a file can declare more than it holds is refused with one line naming the file,
// before VTK's reader would trust it.
#include "tools/view/vtp_check.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "mesh/errors.h"

namespace {

namespace fs = std::filesystem;
using radbake::tools::check_vtp;

const fs::path k_seeds = fs::path(RADBAKE_DATA_DIR) / ".." / "tests" / "fuzz" / "seeds" / "vtp";

std::string read_bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Two triangles over four points, with a cell "radiance", in VTK's ascii format; the pieces a
// case changes are parameters.
struct Ascii {
    std::string points = "4";
    std::string polys = "2";
    std::string radiance = "0.5 0.25 1 0.5 0.25 1";
    std::string radiance_name = "radiance";
    std::string coordinates = "0 0 0 1 0 0 0 1 0 1 1 0";
    std::string connectivity = "0 1 2 1 3 2";
    std::string offsets = "3 6";

    std::string text() const {
        return R"(<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">
  <PolyData>
    <Piece NumberOfPoints=")" +
               points + R"(" NumberOfPolys=")" + polys + R"(">
      <CellData>
        <DataArray type="Float32" Name=")" +
               radiance_name + R"(" NumberOfComponents="3" format="ascii">)" + radiance +
               R"(</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float32" Name="Points" NumberOfComponents="3" format="ascii">)" +
               coordinates + R"(</DataArray>
      </Points>
      <Polys>
        <DataArray type="Int64" Name="connectivity" format="ascii">)" +
               connectivity + R"(</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">)" +
               offsets + R"(</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)";
    }
};

// The message of check_vtp on `bytes`, or "" when it accepts them.
std::string refusal(const std::string& bytes) {
    try {
        check_vtp(bytes, "bad.vtp");
    } catch (const radbake::InputError& e) {
        return e.what();
    }
    return "";
}

void expect_refused(const std::string& bytes, const std::string& words) {
    const std::string what = refusal(bytes);
    ASSERT_FALSE(what.empty()) << "accepted; expected \"" << words << "\"";
    EXPECT_EQ(what.rfind("bad.vtp", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find(words), std::string::npos) << "expected \"" << words << "\" in: " << what;
}

TEST(VtpCheck, AcceptsWhatVtkWritesInEveryMode) {
    // ascii, inline binary, appended raw and base64; uncompressed and zlib; UInt32 and UInt64
    // headers; one zlib block and many (tests/fuzz/seeds/vtp, written by vtkXMLPolyDataWriter),
    // and a bake of the lit test room.
    int files = 0;
    for (const auto& e : fs::directory_iterator(k_seeds)) {
        EXPECT_EQ(refusal(read_bytes(e.path())), "") << e.path();
        ++files;
    }
    EXPECT_EQ(files, 15);
    EXPECT_EQ(refusal(Ascii{}.text()), "");
}

TEST(VtpCheck, RefusesCountsTheDataDoesNotHold) {
    Ascii huge;
    huge.points = "99999999999";
    expect_refused(huge.text(), "NumberOfPoints=\"99999999999\" is not a count");
    Ascii more;
    more.points = "5";
    expect_refused(more.text(), "holds 4 tuples, not 5");
    Ascii cells;
    cells.polys = "3";
    expect_refused(cells.text(), "holds 2 tuples, not 3");
    Ascii negative;
    negative.points = "-4";
    expect_refused(negative.text(), "NumberOfPoints=\"-4\" is not a count");
}

TEST(VtpCheck, RefusesCellsOutsideThePoints) {
    Ascii index;
    index.connectivity = "0 1 2 1 3 4";
    expect_refused(index.text(), "point index 4 of entry 5 is not below NumberOfPoints 4");
    Ascii negative;
    negative.connectivity = "0 1 2 1 -3 2";
    expect_refused(negative.text(), "point index -3");
    Ascii past;
    past.offsets = "3 7";
    expect_refused(past.text(), "the last offset is not the connectivity's size 6");
    Ascii backwards;
    backwards.offsets = "6 3";
    expect_refused(backwards.text(), "cell 1 has fewer than 3 points");
}

TEST(VtpCheck, RefusesAFileWithoutRadiance) {
    Ascii none;
    none.radiance_name = "radiosity";
    expect_refused(none.text(), "no cell array \"radiance\"");
    Ascii grey;
    grey.radiance = "0.5 0.5";
    expect_refused(grey.text(), "values are not whole tuples of 3");
}

TEST(VtpCheck, RefusesValuesThatAreNotNumbers) {
    Ascii nan;
    nan.coordinates = "0 0 0 1 0 0 0 nan 0 1 1 0";
    expect_refused(nan.text(), "\"nan\" is not a number");
    Ascii big;
    big.radiance = "1e39 0 0 0 0 0";
    expect_refused(big.text(), "\"1e39\" is not a number");
}

TEST(VtpCheck, RefusesBrokenXml) {
    const std::string good = Ascii{}.text();
    expect_refused("", "empty file");
    expect_refused(good.substr(0, good.size() / 2), "malformed .vtp");
    expect_refused("this is not XML\n", "not a VTK XML file");
    expect_refused(std::string(100000, '<'), "expected a name");
    std::string deep = "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">";
    for (int i = 0; i < 100; ++i) deep += "<PolyData>";
    expect_refused(deep, "nested too deeply");
    std::string image = good;
    image.replace(image.find("PolyData"), 8, "ImageData");
    expect_refused(image, "type is not PolyData");
    std::string entity = good;
    entity.replace(entity.find("Name=\"Points\""), 13, "Name=\"&xxe;\"");
    expect_refused(entity, "unsupported entity");
    std::string bytes = good;
    bytes[bytes.find("Points")] = '\xff';
    expect_refused(bytes, "byte 255 outside the appended data");
}

// The seed written inline in binary, zlib-compressed (tests/fuzz/seeds/vtp/binary-zlib.vtp).
std::string binary_zlib() { return read_bytes(k_seeds / "binary-zlib.vtp"); }

TEST(VtpCheck, RefusesCorruptBinaryBlocks) {
    // The points' compression header: 1 block of 32768 bytes, 48 in the last, 20 compressed.
    const std::string header = "AQAAAACAAAAwAAAAFAAAAA==";
    const std::string good = binary_zlib();
    const auto at = good.find(header + "eF5jYEAGDfYoXDgfREPYADHwAv0=");
    ASSERT_NE(at, std::string::npos);
    std::string many = good;
    many.replace(at, 8, "////////");  // 2^32 - 1 blocks
    expect_refused(many, "more blocks than the file holds");
    std::string larger = good;
    larger.replace(at + 8, 8, "AACAAP//");  // a last block larger than the block size
    expect_refused(larger, "malformed compression header");
    std::string inflated = good;
    inflated[at + header.size() + 10] ^= 0x01;  // a bit of the deflate stream
    expect_refused(inflated, "does not inflate to its size");
    std::string base64 = good;
    base64[at + header.size() + 3] = '*';
    expect_refused(base64, "malformed base64");
}

TEST(VtpCheck, RefusesAppendedDataOutsideTheBlock) {
    const std::string raw = read_bytes(k_seeds / "appended-raw.vtp");
    const auto at = raw.find("offset=\"106\"");
    ASSERT_NE(at, std::string::npos);
    std::string beyond = raw;
    beyond.replace(at, 12, "offset=\"999999\"");
    expect_refused(beyond, "offset beyond the appended data");
    std::string cut = raw;
    cut.erase(cut.find("</AppendedData>") - 40, 30);
    expect_refused(cut, "bad.vtp");
    std::string missing = raw;
    missing.erase(missing.find("</AppendedData>"), 15);
    expect_refused(missing, "AppendedData has no '_' and </AppendedData>");
}

}  // namespace
