<?xml version="1.0"?>
<!-- vitrail test scene: a 0.2 x 0.2 plane source 1 unit above a grey diffuse floor, facing down;
     a narrow camera looks at the floor point below the lamp's centre. -->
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
  <source name="lamp">
    <geometry type="Null"/>
    <source type="Plane" spectrum="ramp_lamp.xml" power="100"
            ox="-0.1" oy="-0.1" oz="1" ux="0.2" vy="0.2" normalz="-1" samples="10"/>
  </source>
</scenery>
