<!-- Kubelka-Munk K (k) and S (s) written for vitrail's tests, at the four bands of bands4.xml -->
<material type="Pigment">
  <entry wavelength="400" k="1" s="10"/>
  <entry wavelength="500" k="2" s="20"/>
  <entry wavelength="600" k="3" s="30"/>
  <entry wavelength="700" k="4" s="40"/>
</material>
