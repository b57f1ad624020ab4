<?xml version="1.0"?>
<!-- vitrail test scene: a parallel beam (Virtuelium's Directionnal) of power 100 through a 2 x 2
     rectangle 1 unit above a grey diffuse floor, straight down; a camera looks at the floor. -->
<scenery version="2" spectrum="bands4.xml">
  <renderer type="SimpleRenderer" maxdepth="2" scale="1.0"/>
  <camera resx="8" resy="8">
    <geometry type="Perspective" fov="1.0" originx="0" originy="0" originz="0.5"
              lookatx="0" lookaty="0" lookatz="0" upx="1" upy="0" upz="0"/>
    <colorhandler type="CIE" refObserver="CIE_1931" rgbProfile="srgb.txt"/>
  </camera>
  <medium name="grey" spectrum="grey50.xml"/>
  <surface name="floor">
    <geometry type="Plane" finite="1" originx="-5" originy="-5" originz="0"
              ux="10" uy="0" uz="0" vx="0" vy="10" vz="0" normalx="0" normaly="0" normalz="1"/>
    <medium name="grey"/>
  </surface>
  <source name="beam">
    <geometry type="Null"/>
    <source type="Directionnal" spectrum="ramp_lamp.xml" power="100"
            directionx="0" directiony="0" directionz="-1"
            ox="-1" oy="-1" oz="1" ux="2" vy="2"/>
  </source>
</scenery>
