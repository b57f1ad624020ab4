// Every new camera kind (orthographic, fisheye, lat-long, pixel-corner sampling, a crop) and
// every light without a surface (point, spot, parallel beam) gives the same image bit for bit
// whatever the thread count and with 3 sub-domains, for the path and photon integrators.
#include <gtest/gtest.h>

#include "ddm_helpers.h"

namespace vitrail {
namespace {

scene::Scene lit_room(const char* camera, const char* integrator, bool crop) {
    Json j;
    j["camera"] = {
        {"type", camera}, {"eye", {0.2, -0.3, 1.2}}, {"look_at", {0, 1, 0.8}}, {"up", {0, 0, 1}}, {"width", 16},
        {"height", 12}};
    const std::string type = camera;
    if (type == "orthographic") j["camera"]["view_height_m"] = 2.0;
    if (type == "fisheye") j["camera"]["fov_deg"] = 220;
    if (type == "perspective") j["camera"]["pixel_sampling"] = "corner";
    j["render"] = {{"spp", 2}, {"integrator", integrator}, {"max_depth", 5}, {"seed", 11}};
    j["materials"] = {{"wall", {{"type", "diffuse"}, {"reflectance", 0.6}}},
                      {"pillar", {{"type", "diffuse"}, {"reflectance", Json::array({0.7, 0.3, 0.2})}}}};
    j["meshes"] = Json::array({{{"file", "room"}}});
    j["lights"] = Json::array({{{"type", "point"}, {"position", {0.5, 0.5, 1.5}}, {"intensity", 2.0}},
                               {{"type", "spot"},
                                {"position", {-0.8, -0.8, 1.8}},
                                {"direction", {1, 1, -1}},
                                {"cone_angle_deg", 30},
                                {"falloff_deg", 5},
                                {"power", 10.0}},
                               {{"type", "beam"},
                                {"corner", {-0.4, -0.4, 1.95}},
                                {"u", {0.8, 0, 0}},
                                {"v", {0, 0.8, 0}},
                                {"direction", {0.2, 0.1, -1}},
                                {"irradiance", 3.0}}});
    scene::MeshMap m;
    m["room"] = test::merge(test::box_mesh({-1, -1, 0}, {1, 1, 2}, true, "wall"),
                            test::box_mesh({0.1f, 0.2f, 0}, {0.4f, 0.5f, 1.2f}, false, "pillar"));
    scene::Scene s = test::scene_from(j, m);
    s.settings.photon.photons = 3000;
    s.settings.photon.final_gather_rays = 2;
    if (crop) {
        EXPECT_STREQ(s.camera.set_crop(3, 2, 13, 9), "");
    }
    return s;
}

}  // namespace

TEST(LightsCamerasDdm, BitIdenticalAcrossThreadsAndSubDomains) {
    for (const char* camera : {"perspective", "orthographic", "fisheye", "latlong"})
        for (const char* integrator : {"path", "photon"})
            for (bool crop : {false, true}) {
                if (crop && std::string(camera) != "fisheye") continue;
                const scene::Scene s = lit_room(camera, integrator, crop);
                const uint64_t one = test::reference_checksum(s, 1);
                EXPECT_NE(one, 0u) << camera << " " << integrator;
                EXPECT_EQ(test::reference_checksum(s, 2), one) << camera << " " << integrator << " 2 threads";
                EXPECT_EQ(test::ddm_render(s, 3, ddm::DdmOptions{}, 2).checksum, one)
                    << camera << " " << integrator << " 3 sub-domains" << (crop ? " cropped" : "");
            }
}

}  // namespace vitrail
