<?xml version="1.0"?>
<!-- vitrail test scene: one sphere per imported Virtuelium material kind (varnished diffuse, MetalW,
     Alloy, Blended, Mapped, Kubelka-Munk layers, a Fresnel film stack) over a grey floor, lit by a
     plane source and a Directionnal beam. -->
<scenery version="2" spectrum="bands4.xml">
  <renderer type="PhotonMapping" maxdepth="4" nbglobalphotons="2000" globalphotonradius="0.3" nbglobalsamples="10" nbsamples="2"/>
  <camera resx="48" resy="16">
    <geometry type="Perspective" fov="20" originx="0" originy="-12" originz="1.5" lookatx="0" lookaty="0" lookatz="0.5"/>
    <colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt"/>
  </camera>
  <medium name="grey" spectrum="grey50.xml"/>
  <medium name="varnish" spectrum="grey50.xml" indices="coat15.xml"/>
  <medium name="gold" indices="gold_kappa.xml" opaque="1"/>
  <medium name="goldk" indices="gold_k.xml" opaque="1"/>
  <medium name="coat" indices="coat15.xml"/>
  <medium name="km" pigments="km.xml"/>
  <surface name="floor">
    <geometry type="Plane" finite="1" originx="-10" originy="-10" originz="0" ux="20" vy="20" normalz="1"/>
    <medium name="grey"/>
  </surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="-3" centerz="0.5"/><medium name="varnish"/></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="-2" centerz="0.5"/>
    <material type="MetalW" tangent="0.1" bitangent="0.4"><metal name="gold"/></material></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="-1" centerz="0.5"/>
    <material type="Alloy" roughness="0.04"><metal name="gold" coef="0.5"/><metal name="goldk" coef="0.5"/></material></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="0" centerz="0.5"/>
    <material type="Blended"><material factor="0.5" type="Layered"/>
      <material factor="0.3" type="MetalB" roughness="0.1"><metal name="gold"/></material></material>
    <medium name="grey"/></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="1" centerz="0.5"/>
    <material type="Mapped"><material type="Layered" map="mask.png"/>
      <material type="MetalB" map="mask.png"><metal name="gold"/></material></material>
    <medium name="grey"/></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="2" centerz="0.5"/>
    <material type="Layered"><layer medium="km" thickness="0.2"/></material><medium name="grey"/></surface>
  <surface><geometry type="Sphere" radius="0.5" centerx="3" centerz="0.5"/>
    <material type="Layered" roughness="0.04"><layer medium="coat" thickness="300E-9"/><layer medium="default" thickness="200E-9"/>
      <layer medium="coat" thickness="300E-9"/></material><medium name="gold"/></surface>
  <source name="lamp"><geometry type="Null"/>
    <source type="Plane" spectrum="ramp_lamp.xml" power="200" ox="-1" oy="-1" oz="4" ux="2" vy="2" normalz="-1"/>
  </source>
  <source name="beam"><geometry type="Null"/>
    <source type="Directionnal" spectrum="ramp_lamp.xml" power="50" directionx="0.3" directiony="0.3" directionz="-1"
            ox="-5" oy="-5" oz="5" ux="10" vy="10"/>
  </source>
</scenery>
