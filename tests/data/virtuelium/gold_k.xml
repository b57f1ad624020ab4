<material type="Dielectric">
  <entry wavelength="400" n="1.5" k="1.8"/>
  <entry wavelength="700" n="0.2" k="4.0"/>
</material>
