<!-- A clear outside medium of n = 1.25, written for vitrail's tests -->
<material type="Dielectric">
  <entry wavelength="350" n="1.25"/>
  <entry wavelength="800" n="1.25"/>
</material>
