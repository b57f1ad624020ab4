<!-- A lamp spectrum written for vitrail's tests: 1, 2, 3, 4 at the four bands of bands4.xml -->
<illuminant>
  <entry wavelength="400" value="1"/>
  <entry wavelength="500" value="2"/>
  <entry wavelength="600" value="3"/>
  <entry wavelength="700" value="4"/>
</illuminant>
